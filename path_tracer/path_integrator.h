// Orchestration of the reference path tracer: its worker (path_tracer.h) in the one camera
// render loop (image/camera_render.h).
#pragma once

#include <chrono>

#include "core/cancel.h"
#include "core/progress.h"
#include "image/camera_render.h"
#include "path_tracer/path_tracer_settings.h"
#include "scene/render_scene.h"

namespace twopass {

using PathRenderResult = CameraRenderResult;

// Renders `camera`'s view. Layers: "" (R, G, B, A), in scenes with media "volume" (R, G, B:
// the part of the beauty whose first non-specular vertex is in a medium), "albedo" (R, G, B),
// "N" (X, Y, Z), "Z" (Z, +inf where no sample hit). Metadata: method=path, spp, seed, renderSeconds,
// maxDepth, rays (and nonFiniteSamples if any).
//
// Budgets: samplesPerPixel samples, or with timeBudgetSeconds > 0 (counted from `start`)
// whole passes of samples over the image while the next pass is predicted to fit in the
// time left (at least one sample per pixel; samplesPerPixel > 0 is then also an upper
// bound). Bit-identical for any thread count; on cancellation the partial image with
// interrupted = true (renderCameraImage). Throws InputError for invalid settings.
PathRenderResult renderPathTraced(const RenderScene& scene, const Camera& camera, const PathTracerSettings& settings,
                                  const CancelToken& cancel, const ProgressCallback& progress,
                                  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());

}  // namespace twopass
