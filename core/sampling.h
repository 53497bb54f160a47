// Warps from uniform numbers in [0,1)^2 to directions and points, with their densities.
// Local frames have the normal along +z.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/math.h"

namespace twopass {

// Concentric map (Shirley & Chiu 1997): uniform on the unit disk, low distortion.
inline Vec2 sampleUniformDisk(Vec2 u) {
  const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;
  if (a == 0.0f && b == 0.0f) return {0.0f, 0.0f};
  float r, phi;
  if (std::fabs(a) > std::fabs(b)) {
    r = a;
    phi = (kPi / 4.0f) * (b / a);
  } else {
    r = b;
    phi = kPi / 2.0f - (kPi / 4.0f) * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

// Cosine-weighted hemisphere around +z (Malley's method); pdf = cos / pi.
inline Vec3 sampleCosineHemisphere(Vec2 u) {
  const Vec2 d = sampleUniformDisk(u);
  const float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
  return {d.x, d.y, z};
}
inline float cosineHemispherePdf(float cosTheta) { return cosTheta > 0.0f ? cosTheta * kInvPi : 0.0f; }

// Direction with a given cosine to +z and azimuth 2 pi u.
inline Vec3 directionFromCosine(float cosTheta, float u) {
  const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
  const float phi = 2.0f * kPi * u;
  return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}

// Uniform over the sphere; pdf = 1 / (4 pi).
inline Vec3 sampleUniformSphere(Vec2 u) { return directionFromCosine(1.0f - 2.0f * u.x, u.y); }

// Power heuristic with beta = 2 (Veach 1997) for a one-sample-per-technique MIS weight.
inline float powerHeuristic(float pdfThis, float pdfOther) {
  const float a = pdfThis * pdfThis, b = pdfOther * pdfOther;
  return a > 0.0f ? a / (a + b) : 0.0f;
}

// Russian roulette by throughput, the eta^2 factors of refraction taken out (radiance inside
// glass is compressed, not lost, and is scaled back on the way out): survival probability.
inline float throughputSurvival(Vec3 throughput, float radianceScale) {
  return std::min(1.0f, maxComponent(throughput) / radianceScale);
}

}  // namespace twopass
