// The rough first-pass image (METHOD.md section 1): camera rays, mirror and glass traced,
// and at the first diffuse hit the pass-1 solution shown directly: the emitted radiance
// plus albedo(x) * H / pi, H the leaf's stored irradiance (flat) or its interpolation from
// corner values (smooth: continuous across leaf edges, T-junctions and the shared edges of
// coplanar patches), so textures modulate it.
#pragma once

#include <cstdint>

#include "image/rendered_image.h"
#include "pass1_hmcr/pass1_solution.h"
#include "scene/render_scene.h"

namespace twopass {

struct FirstPassImageSettings {
  int width = 640, height = 480;
  // Jittered; also averages the Fresnel choice at glass. The image has no noise of its own but
  // edges do: at 4 spp, pixels that mix an emitter and a wall made most of its error. Kitchen,
  // 160 x 90, 2M-particle pass 1, relative MSE against the 16384-spp reference, seeds 1 / 3:
  // 4 spp 0.0205 / 0.0461, 16 spp 0.0097 / 0.0119, 64 spp 0.0066 / 0.0065; at 640 x 480 on two
  // threads 16 spp take 0.5 s more than 4.
  int samplesPerPixel = 16;
  int maxSpecularDepth = 8;   // mirror / glass bounces per camera path
  bool smooth = true;         // corner interpolation instead of flat leaf values
  uint64_t seed = 1;
};

// Layers, as the path tracer's where they share a name: "" (R, G, B, A); "albedo" (R, G, B):
// base colour at the first diffuse hit, tinted by the specular chain before it; "N"
// (X, Y, Z): unit shading normal at the first hit, facing the camera side; "Z": distance to
// the first hit (infinity where the ray escapes); and "elements" (R, G, B): a false colour
// per leaf element at the first diffuse hit (black where there is none), to show the
// refinement. All but "elements" (first sample) are averages over the pixel's samples.
// Metadata: method=firstpass, shading=flat|smooth, spp, seed, pass1Particles,
// pass1Iterations, pass1Elements, pass1Leaves, pass1Links.
// Smooth shading uses the solution's corner values when it has them, else builds a local
// table (so a const solution, e.g. the one a Pass1IterationCallback sees, works as is).
// Bit-identical for any thread count. Throws InputError for a bad resolution or camera.
RenderedImage renderFirstPassImage(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings);

}  // namespace twopass
