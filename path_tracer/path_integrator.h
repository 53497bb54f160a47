// Orchestration of the reference path tracer: image tiles in parallel (TBB), sample and
// wall-clock budgets, cancellation, progress, and the output layers.
#pragma once

#include "core/cancel.h"
#include "core/progress.h"
#include "image/rendered_image.h"
#include "path_tracer/path_tracer_settings.h"
#include "scene/render_scene.h"

namespace twopass {

struct PathRenderResult {
  RenderedImage image;
  int samplesPerPixel = 0;  // samples every pixel received (complete passes)
  double seconds = 0;
  bool interrupted = false;
  uint64_t raysTraced = 0;  // intersection and shadow rays traced
  // Samples whose radiance came out NaN or infinite, dropped (counted as black); also in
  // the metadata as nonFiniteSamples when not zero. Zero in every test scene.
  uint64_t nonFiniteSamples = 0;
};

// Renders `camera`'s view. Layers: "" (R, G, B, A), "albedo" (R, G, B), "N" (X, Y, Z),
// "Z" (Z, +inf where no sample hit). Metadata: method=path, spp, seed, renderSeconds,
// maxDepth, rays (and nonFiniteSamples if any).
//
// Budgets: samplesPerPixel samples, or with timeBudgetSeconds > 0 whole passes of samples
// over the image while the next pass is predicted to fit in the time left (at least one
// sample per pixel; samplesPerPixel > 0 is then also an upper bound). The image is
// bit-identical for any thread count. On cancellation (polled per tile) the partial image
// is returned, every pixel divided by its own sample count (pixels without samples are 0
// with A = 0), with interrupted = true. Throws InputError for invalid settings.
PathRenderResult renderPathTraced(const RenderScene& scene, const Camera& camera, const PathTracerSettings& settings,
                                  const CancelToken& cancel, const ProgressCallback& progress);

}  // namespace twopass
