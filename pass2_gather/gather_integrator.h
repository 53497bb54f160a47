// Orchestration of pass 2 (METHOD.md section 2): its worker (gather_tracer.h) in the one
// camera render loop (image/camera_render.h).
#pragma once

#include <chrono>
#include <cstdint>

#include "core/cancel.h"
#include "core/progress.h"
#include "image/camera_render.h"
#include "pass1_solution/pass1_solution.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/pass2_settings.h"
#include "scene/render_scene.h"

namespace twopass {

using Pass2RenderResult = CameraRenderResult;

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
// with interrupted = true. The time budget and renderSeconds cover building the gather
// tables (and, with smoothGather, the corner table) and the rendering. Throws InputError for
// invalid settings.
Pass2RenderResult renderFinalGather(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress);

// The gather tables renderFinalGather builds for `settings`: GatherMixture(solution)
// (milliseconds on the repository's scenes), and for final mode with smoothGather the corner
// table (without which gather rays read flat element values), and with adaptiveShare each
// chain head's learned BSDF share (mixture_learning.h: a few rays per head).
GatherMixture buildGatherTables(const RenderScene& scene, const Pass1Solution& solution, const Pass2Settings& settings);

// The same with gather tables built beforehand (once for several frames from one solution);
// the time budget and renderSeconds count from `start`, so a caller that built the tables
// for this frame passes the time it started building them.
Pass2RenderResult renderFinalGather(const RenderScene& scene, const GatherMixture& mixture, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress,
                                    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());

}  // namespace twopass
