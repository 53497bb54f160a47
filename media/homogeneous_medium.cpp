#include "media/homogeneous_medium.h"

#include <algorithm>
#include <cmath>

#include "core/sampling.h"

namespace twopass {
namespace {

constexpr float kInv4Pi = 0.25f * kInvPi;

// Below this |g| the closed-form inversion loses precision: sample the sphere uniformly.
constexpr float kIsotropicG = 1e-3f;

Rgb exponential(Rgb sigmaT, float distance) {
  return {std::exp(-sigmaT.x * distance), std::exp(-sigmaT.y * distance), std::exp(-sigmaT.z * distance)};
}

}  // namespace

float henyeyGreenstein(Vec3 wo, Vec3 wi, float g) {
  // cos of the angle between the travel directions -wi (in) and wo (out) is -dot(wo, wi).
  const float denominator = 1.0f + g * g + 2.0f * g * dot(wo, wi);
  return kInv4Pi * (1.0f - g * g) / (denominator * std::sqrt(std::max(denominator, 1e-12f)));
}

Vec3 sampleHenyeyGreenstein(Vec3 wo, float g, Vec2 u, float* pdf) {
  float cosTravel;  // cosine between -wi and wo
  if (std::fabs(g) < kIsotropicG) {
    cosTravel = 1.0f - 2.0f * u.x;
  } else {
    const float square = (1.0f - g * g) / (1.0f + g - 2.0f * g * u.x);
    cosTravel = std::clamp((1.0f + g * g - square * square) / (2.0f * g), -1.0f, 1.0f);
  }
  // The travel direction after scattering, around wo; wi points the other way.
  const Vec3 local = directionFromCosine(cosTravel, u.y);
  const Vec3 wi = -Frame(wo).toWorld(local);
  *pdf = henyeyGreenstein(wo, wi, g);
  return wi;
}

Rgb HomogeneousMediumModel::transmittance(float distance) const { return exponential(medium_.sigmaT(), distance); }

FreeFlight HomogeneousMediumModel::sampleFreeFlight(float tMax, float uDistance, int heroChannel) const {
  const Rgb sigmaT = medium_.sigmaT();
  const float sigma = sigmaT[heroChannel];
  FreeFlight flight;
  const float t = sigma > 0.0f ? -std::log1p(-uDistance) / sigma : kInfinity;
  if (t < tMax) {
    const Rgb tr = exponential(sigmaT, t);
    const Rgb density = sigmaT * tr;
    const float hero = density[heroChannel];
    flight.distance = t;
    flight.scattered = true;
    if (hero > 0.0f) {
      flight.weight = tr * medium_.sigmaS / hero;
      flight.pdfRatio = density / hero;
    } else {  // underflow far beyond every mean free path
      flight.weight = Rgb(0.0f);
    }
    return flight;
  }
  const Rgb tr = exponential(sigmaT, tMax);
  const float hero = tr[heroChannel];
  flight.distance = tMax;
  if (hero > 0.0f) {
    flight.weight = tr / hero;
    flight.pdfRatio = tr / hero;
  } else {
    flight.weight = Rgb(0.0f);
  }
  return flight;
}

}  // namespace twopass
