// Orchestration of pass 2 (METHOD.md section 2): image tiles in parallel (TBB), sample and
// wall-clock budgets, cancellation, progress and the output layers, as the path tracer's.
#pragma once

#include <cstdint>

#include "core/cancel.h"
#include "core/progress.h"
#include "image/rendered_image.h"
#include "pass1_hmcr/pass1_solution.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/pass2_settings.h"
#include "scene/render_scene.h"

namespace twopass {

struct Pass2RenderResult {
  RenderedImage image;
  int samplesPerPixel = 0;  // samples every pixel received (complete passes)
  double seconds = 0;       // wall clock, including building the gather tables when renderFinalGather builds them
  bool interrupted = false;
  uint64_t raysTraced = 0;  // intersection and shadow rays
  // Samples whose light came out NaN or infinite, dropped (counted as black); also in the
  // metadata as nonFiniteSamples when not zero.
  uint64_t nonFiniteSamples = 0;
};

// Renders `camera`'s view from a pass-1 solution of the same scene. Layers: "" (R, G, B,
// A), "direct", "indirect" (R, G, B; beauty = direct + indirect), "firstpass" (R, G, B:
// the pass-1 radiosity B / pi at the first diffuse hit, emission included, through the
// specular chain), "albedo" (R, G, B), "N" (X, Y, Z), "Z" (Z, +inf where nothing was hit).
// Metadata: method=final or guided, spp, seed, renderSeconds, maxDepth, rays, alpha,
// shortRayFactor (and nonFiniteSamples if any).
//
// Budgets, determinism and cancellation as renderPathTraced: samplesPerPixel, or with
// timeBudgetSeconds > 0 whole passes while the next is predicted to fit (at least one);
// bit-identical for any thread count; on cancellation (polled per tile) the partial image
// with interrupted = true. The time budget covers building the gather tables (and, with
// smoothGather, the corner table) and the rendering. Throws InputError for invalid settings.
Pass2RenderResult renderFinalGather(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress);

// The gather tables renderFinalGather builds for `settings`: GatherMixture(solution)
// (milliseconds on the repository's scenes), and for final mode with smoothGather the corner
// table (without which gather rays read flat element values).
GatherMixture buildGatherTables(const Pass1Solution& solution, const Pass2Settings& settings);

// The same with gather tables built beforehand: build them once to render several frames
// from one solution (`twopass render --camera all`).
Pass2RenderResult renderFinalGather(const RenderScene& scene, const GatherMixture& mixture, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress);

}  // namespace twopass
