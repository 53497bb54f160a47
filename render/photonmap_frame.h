// The photon-map baseline as a method of the table (render/render_methods.h): the maps
// traced once per run within their share of the time budget, then each frame's image.
#pragma once

#include "render/render_methods.h"

namespace twopass {

// Under --time, the share of the (first) frame's budget spent tracing photons; the image
// takes the rest. Cornell box and kitchen: bench/PHOTONMAP.md.
inline constexpr double kPhotonTraceShare = 0.25;

FrameResult renderPhotonMapFrame(MethodContext& context);

}  // namespace twopass
