// Settings of the reference path tracer: the shared camera-render settings, 64 samples per
// pixel by default.
#pragma once

#include "image/camera_render.h"

namespace twopass {

// How light sources are found from surface and medium vertices. Mis (the default) combines
// next-event estimation and BSDF / phase sampling; the other two use one alone, so tests can
// check that all three agree.
enum class LightStrategy { Mis, NextEventOnly, ScatteringOnly };

struct PathTracerSettings : CameraRenderSettings {
  PathTracerSettings() { samplesPerPixel = 64; }
  LightStrategy lightStrategy = LightStrategy::Mis;
};

}  // namespace twopass
