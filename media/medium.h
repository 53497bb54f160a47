// Participating media as both passes will ask for them (METHOD.md section 0): what a scene
// describes (homogeneous media in 1/m, RGB, and a Henyey-Greenstein g), which medium a point
// is in, and the questions a ray segment through one asks: free flight, transmittance and
// the phase function. The reference path tracer asks today; both passes with issue 24.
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
  // The single-scattering albedo sigma_s / sigma_t per channel (0 where sigma_t is).
  Rgb albedo() const {
    const Rgb t = sigmaT();
    return {t.x > 0 ? sigmaS.x / t.x : 0.0f, t.y > 0 ? sigmaS.y / t.y : 0.0f, t.z > 0 ? sigmaS.z / t.z : 0.0f};
  }
};

// An index into SceneDescription::media, or kVacuum.
using MediumIndex = uint32_t;
inline constexpr MediumIndex kVacuum = UINT32_MAX;

// Where a ray segment through a medium stops: a scattering event at `distance`, or the end of
// the segment. The distance was drawn from one channel's density (the hero channel, kept for a
// whole path so that coloured media stay unbiased with bounded weights):
//  - weight[c] = f_c / p_hero, f_c = T_c(t) sigma_s,c at an event, T_c(tMax) at the end;
//  - pdfRatio[c] = p_c / p_hero, the density channel c's sampling would have had.
// Alone, weight / mean(pdfRatio) is the one-sample MIS estimate over the channels; along a
// path multiply both, and divide the path's light by the mean of the product of the ratios
// (the balance heuristic over channels for the whole path, as in pbrt-v4's volpath), which
// bounds the weight of channel c by 3 x its albedo, however many events.
struct FreeFlight {
  float distance = 0;
  bool scattered = false;
  Rgb weight{1.0f};
  Rgb pdfRatio{1.0f};
};

inline float meanOf(Rgb v) { return (v.x + v.y + v.z) / 3.0f; }

// What a pass asks of the medium a segment crosses. Implementations must be pure functions
// of their arguments (random numbers come from the caller's (seed, pixel, sample) or
// (seed, pass, particle) stream).
class Medium {
 public:
  virtual ~Medium() = default;
  // A free flight along a segment of length tMax (unit direction), its distance drawn from
  // heroChannel's density (0, 1 or 2) with the uniform number uDistance.
  virtual FreeFlight sampleFreeFlight(float tMax, float uDistance, int heroChannel) const = 0;
  // Transmittance along `distance`, per channel.
  virtual Rgb transmittance(float distance) const = 0;
  // Phase function value for light arriving along -wi and leaving along wo (unit vectors,
  // pointing away from the point), and a sample of wi with its solid-angle density.
  virtual float phase(Vec3 wo, Vec3 wi) const = 0;
  virtual Vec3 samplePhase(Vec3 wo, Vec2 u, float* pdf) const = 0;
};

}  // namespace twopass
