// Settings of the reference path tracer.
#pragma once

#include <cstdint>

namespace twopass {

struct PathTracerSettings {
  int width = 640, height = 480;
  // Samples per pixel; with a time budget the maximum (0 = as many as the time allows).
  int samplesPerPixel = 64;
  double timeBudgetSeconds = 0; /*0 = none*/
  // Maximum number of scattering events: 0 shows emitters only, 1 is direct lighting.
  int maxDepth = 64;
  uint64_t seed = 1;
};

}  // namespace twopass
