// Settings of the reference path tracer: the shared camera-render settings, 64 samples per
// pixel by default.
#pragma once

#include "image/camera_render.h"

namespace twopass {

struct PathTracerSettings : CameraRenderSettings {
  PathTracerSettings() { samplesPerPixel = 64; }
};

}  // namespace twopass
