// The radiosity solution seen from a camera, through the one camera render loop
// (image/camera_render.h): at the first surface hit, its emitted radiance plus
// albedo(x) x (H + H_ambient) / pi, H the irradiance of the side facing the camera,
// interpolated from the element's vertices (Gouraud) or their mean (flat), so textures keep
// their detail; H_ambient is Cohen et al.'s ambient term (RadiositySolution::ambientIrradiance),
// off by a setting. Mirrors and glass are shown as the diffuse elements the solve made of
// them; index-matched boundaries are passed through; media are ignored.
#pragma once

#include <chrono>

#include "core/cancel.h"
#include "core/progress.h"
#include "image/camera_render.h"
#include "radiosity/radiosity_solver.h"
#include "scene/render_scene.h"

namespace twopass {

struct RadiosityImageSettings : CameraRenderSettings {
  // As the first-pass image: no noise of its own, jittered samples only smooth the edges.
  RadiosityImageSettings() { maxDepth = 8; }
  bool smooth = true;   // Gouraud; false: flat elements
  bool ambient = true;  // add the ambient term
};

// Layers: "" (R, G, B, A); "albedo" (R, G, B) at the first hit; "N" and "Z" as the path
// tracer's; "elements" (R, G, B): a false colour per element in the pixel's first sample.
// Metadata: method=radiosity, shading, ambient, radiosityElements, radiosityVertices,
// radiosityShots, radiosityUnshot (fraction), radiositySeconds, radiositySecondsToUnshot1 and
// ...01 (when the unshot fraction fell to 1% and 0.1%; -1: never), radiosityRays,
// radiosityBytes. Bit-identical for any thread count.
CameraRenderResult renderRadiosity(const RenderScene& scene, const RadiositySolution& solution, const Camera& camera,
                                   const RadiosityImageSettings& settings, const CancelToken& cancel,
                                   const ProgressCallback& progress,
                                   std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());

}  // namespace twopass
