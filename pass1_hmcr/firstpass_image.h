// The rough first-pass image (METHOD.md section 1): camera rays, mirror and glass traced,
// and at the first diffuse hit the pass-1 solution shown directly: the emitted radiance
// plus albedo(x) * H / pi, H the leaf's stored irradiance (flat) or its interpolation from
// corner values (smooth, crack-free at T-junctions inside a patch), so textures modulate it.
#pragma once

#include <cstdint>

#include "image/rendered_image.h"
#include "pass1_hmcr/pass1_solution.h"
#include "scene/render_scene.h"

namespace twopass {

struct FirstPassImageSettings {
  int width = 640, height = 480;
  int samplesPerPixel = 4;    // jittered; also averages the Fresnel choice at glass
  int maxSpecularDepth = 8;   // mirror / glass bounces per camera path
  bool smooth = true;         // corner interpolation instead of flat leaf values
  uint64_t seed = 1;
};

// Layers: "" (R, G, B, A) and "elements" (R, G, B): a false colour per leaf element at the
// first diffuse hit (black where there is none), to show the refinement. The solution's
// corner values are built on demand when smooth shading needs them (hence non-const).
// Bit-identical for any thread count. Throws InputError for a bad resolution or camera.
RenderedImage renderFirstPassImage(const RenderScene& scene, Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings);

}  // namespace twopass
