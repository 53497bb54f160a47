// The rough first-pass image (METHOD.md section 1): camera rays, mirror and glass traced,
// and at the first diffuse hit the pass-1 solution shown directly: the emitted radiance
// plus albedo(x) * H / pi, H the leaf's stored irradiance (flat) or its interpolation from
// corner values (smooth: continuous across leaf edges, T-junctions and the shared edges of
// coplanar patches), so textures modulate it. Rendered in the one camera render loop
// (image/camera_render.h), so it has progress, cancellation and a time budget.
#pragma once

#include <chrono>
#include <cstdint>

#include "core/cancel.h"
#include "core/progress.h"
#include "image/camera_render.h"
#include "pass1_solution/pass1_solution.h"
#include "scene/render_scene.h"

namespace twopass {

// maxDepth: mirror / glass bounces per camera path.
struct FirstPassImageSettings : CameraRenderSettings {
  // 16 jittered samples (they also average the Fresnel choice at glass): the image has no
  // noise of its own but edges do. Measured: bench/SPEED_ACCURACY.md,
  // "FirstPassImageSettings::samplesPerPixel".
  FirstPassImageSettings() { maxDepth = 8; }
  bool smooth = true;  // corner interpolation instead of flat leaf values
};

// Layers, as the path tracer's where they share a name: "" (R, G, B, A); "albedo" (R, G, B):
// base colour at the first diffuse hit, tinted by the specular chain before it; "N"
// (X, Y, Z): unit shading normal at the first hit, facing the camera side; "Z": distance to
// the first hit (infinity where the ray escapes); and "elements" (R, G, B): a false colour
// per leaf element at the first diffuse hit of the pixel's first sample (black where there
// is none), to show the refinement. Metadata: method=firstpass, spp, seed, renderSeconds,
// maxDepth, rays, shading=flat|smooth, pass1Particles, pass1Iterations, pass1Elements,
// pass1Leaves, pass1Links.
// Smooth shading uses the solution's corner values when it has them, else builds a local
// table (so a const solution, e.g. the one a Pass1IterationCallback sees, works as is).
// Bit-identical for any thread count. Throws InputError for bad settings or camera.
CameraRenderResult renderFirstPass(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings, const CancelToken& cancel,
                                   const ProgressCallback& progress,
                                   std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());

// The image alone, without cancellation or progress.
RenderedImage renderFirstPassImage(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings);

}  // namespace twopass
