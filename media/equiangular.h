// Equiangular sampling (Kulla and Fajardo, "Importance Sampling Techniques for Path Tracing in
// Participating Media", EGSR 2012): a distance t along a ray segment [begin, end] with density
// proportional to 1 / r(t)^2, r the distance to a point light, which is what single
// scattering from that light falls off with. Where the ray passes a small light closely (a
// spot in a dark hall, a lamp in thin haze) free-flight distances rarely land near it, and
// these do.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/math.h"

namespace twopass {

// The segment seen from the light: where along the unit-direction ray it comes closest
// (`closest`, the parameter t of that point) and how close (`height`).
struct EquiangularFrame {
  float closest = 0, height = 0, thetaBegin = 0, thetaEnd = 0;
  EquiangularFrame(Vec3 origin, Vec3 direction, Vec3 light, float begin, float end) {
    closest = dot(light - origin, direction);
    // A ray through the light itself: a height of zero would put all density at one point.
    height = std::max(length(origin + direction * closest - light), 1e-6f * std::max(1.0f, std::fabs(closest)));
    thetaBegin = std::atan2(begin - closest, height);
    thetaEnd = std::atan2(end - closest, height);
  }
  float sample(float u, float* pdf) const {
    const float theta = thetaBegin + u * (thetaEnd - thetaBegin);
    const float t = closest + height * std::tan(theta);
    *pdf = density(t);
    return t;
  }
  float density(float t) const {
    const float offset = t - closest, span = thetaEnd - thetaBegin;
    return span > 0.0f ? height / (span * (height * height + offset * offset)) : 0.0f;
  }
};

}  // namespace twopass
