// What every method's frame function shares (render_methods.cpp, photonmap_frame.cpp): the
// frame's size, depth and seed into its camera-render settings, and its result.
#pragma once

#include <chrono>
#include <string>
#include <utility>

#include "image/camera_render.h"
#include "render/render_methods.h"

namespace twopass {

inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The frame's size and the request's depth and seed; the sample count and time are each
// method's to choose.
inline void setFrame(CameraRenderSettings& settings, const MethodContext& c) {
  settings.width = c.frame.width;
  settings.height = c.frame.height;
  settings.maxDepth = c.request.maxDepth;
  settings.seed = frameSeed(c.request.seed, c.frame.frame);
}

inline FrameResult frameResult(CameraRenderResult&& render, const MethodContext& c, std::string summary) {
  FrameResult result;
  result.image = std::move(render.image);
  result.summary = std::move(summary);
  result.interrupted = render.interrupted;
  result.samplesPerPixel = render.samplesPerPixel;
  result.renderSeconds = render.seconds;
  result.wallSeconds = secondsSince(c.start);
  if (c.shared.solution) result.pass1 = c.shared.solution->statistics;
  return result;
}

}  // namespace twopass
