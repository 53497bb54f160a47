// Participating media as both passes will ask for them (METHOD.md section 0): what a scene
// describes (homogeneous media in 1/m, RGB, and a Henyey-Greenstein g), which medium a point
// is in, and the questions a ray segment through one asks: free flight, transmittance and
// the phase function. The media issues fill it; today a scene has no media, every point is
// in vacuum, and no method asks.
#pragma once

#include <cstdint>
#include <string>

#include "core/math.h"

namespace twopass {

// A homogeneous medium: inside the closed meshes of a material, or filling the scene.
struct HomogeneousMedium {
  std::string name;     // where it came from, for messages (material name, "scene")
  Rgb sigmaA{0.0f};     // absorption, 1/m
  Rgb sigmaS{0.0f};     // scattering, 1/m
  float g = 0.0f;       // Henyey-Greenstein asymmetry, in (-1, 1)
  Rgb sigmaT() const { return sigmaA + sigmaS; }
};

// An index into SceneDescription::media, or kVacuum.
using MediumIndex = uint32_t;
inline constexpr MediumIndex kVacuum = UINT32_MAX;

// Where a ray segment through a medium stops: a scattering event at `distance`, or the end
// of the segment; `weight` is transmittance x sigma_s / pdf (or transmittance / P(no event)),
// per channel, so that coloured media stay unbiased.
struct FreeFlight {
  float distance = 0;
  bool scattered = false;
  Rgb weight{1.0f};
};

// What a pass asks of the medium a segment crosses. Implementations must be pure functions
// of their arguments (random numbers come from the caller's (seed, pixel, sample) or
// (seed, pass, particle) stream).
class Medium {
 public:
  virtual ~Medium() = default;
  // A free flight along a segment of length tMax (unit direction), from uniform numbers.
  virtual FreeFlight sampleFreeFlight(float tMax, float uDistance, float uChannel) const = 0;
  // Transmittance along `distance`, per channel.
  virtual Rgb transmittance(float distance) const = 0;
  // Phase function value for light arriving along -wi and leaving along wo (unit vectors,
  // pointing away from the point), and a sample of wi with its solid-angle density.
  virtual float phase(Vec3 wo, Vec3 wi) const = 0;
  virtual Vec3 samplePhase(Vec3 wo, Vec2 u, float* pdf) const = 0;
};

}  // namespace twopass
