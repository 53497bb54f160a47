// The settings of classic progressive-refinement radiosity (Cohen et al. 1988), the source
// lecture's baseline (METHOD.md section 3): a uniform mesh, shooting from the element of
// largest unshot power, form factors by ray casting to the receivers' vertices (Wallace et
// al. 1989), the ambient term for progressive display, Gouraud display.
#pragma once

#include <cstdint>

namespace twopass {

struct RadiositySettings {
  // Longest element edge in metres; 0: the scene's bounding diagonal / kDiagonalsPerElement.
  // The work to a given unshot fraction grows as the square of the element count (shots x
  // vertices): to 1% on the Cornell box diagonal / 50 took 332 s (22,610 elements), / 20
  // 14 s (3,792 elements, 4.8 cm), both with 4 samples for every receiver, 3.5 s with one
  // for far receivers; under load 4-9 on 2 cores (bench/RADIOSITY.md).
  float elementSize = 0;
  static constexpr float kDiagonalsPerElement = 20;
  // Stop once the unshot power is at most this fraction of the emitted power.
  double unshotFraction = 0.01;
  double timeBudgetSeconds = 0;  // 0: none; else the solve stops when it is spent
  uint64_t maxShots = 0;         // 0: no limit (tests use it to stop early)
  // Sample points on the shooter per receiver vertex (Wallace's n).
  int shooterSamples = 4;
  uint64_t seed = 1;
};

// Throws InputError naming the setting when it is out of range.
void validateRadiositySettings(const RadiositySettings& settings);

}  // namespace twopass
