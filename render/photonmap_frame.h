// The photon-map baseline as a method of the table (render/render_methods.h): the maps
// traced once per run within their share of the time budget, then each frame's image.
#pragma once

#include "render/render_methods.h"

namespace twopass {

// Under --time, the share of the (first) frame's budget spent tracing photons; the image
// takes the rest. At 2 and 4 s on the kitchen 0.1 gave 0.65 and 0.73 of 0.25's relative MSE
// (0.5: 1.5 and 1.0); on the caustic scene 1.0 and 1.2 (bench/PHOTONMAP.md).
inline constexpr double kPhotonTraceShare = 0.1;

FrameResult renderPhotonMapFrame(MethodContext& context);

}  // namespace twopass
