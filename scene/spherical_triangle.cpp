#include "scene/spherical_triangle.h"

#include <algorithm>
#include <cmath>

namespace twopass {

namespace {

struct D3 {
  double x, y, z;
  D3 operator+(D3 o) const { return {x + o.x, y + o.y, z + o.z}; }
  D3 operator-(D3 o) const { return {x - o.x, y - o.y, z - o.z}; }
  D3 operator*(double s) const { return {x * s, y * s, z * s}; }
};
D3 toD3(Vec3 v) { return {v.x, v.y, v.z}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(D3 a) { return std::sqrt(dot(a, a)); }
D3 normalize(D3 a) {
  const double l = length(a);
  return l > 0 ? a * (1.0 / l) : D3{0, 0, 0};
}
// Unit tangent at `from` of the great arc towards `to`.
D3 arcTangent(D3 from, D3 to) { return normalize(to - from * dot(to, from)); }

}  // namespace

double sphericalTriangleSolidAngle(Vec3 reference, Vec3 p0, Vec3 p1, Vec3 p2) {
  const D3 r = toD3(reference);
  const D3 a = toD3(p0) - r, b = toD3(p1) - r, c = toD3(p2) - r;
  const double la = length(a), lb = length(b), lc = length(c);
  const double numerator = std::fabs(dot(a, cross(b, c)));
  const double denominator = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  if (!(numerator > 0)) return 0.0;
  return 2.0 * std::atan2(numerator, denominator);
}

Vec3 sampleSphericalTriangle(Vec3 reference, Vec3 p0, Vec3 p1, Vec3 p2, double solidAngle, Vec2 u) {
  const D3 r = toD3(reference);
  const D3 A = normalize(toD3(p0) - r), B = normalize(toD3(p1) - r), C = normalize(toD3(p2) - r);
  // The interior angle alpha at A, by its cosine and sine (the arcs' unit tangents at A).
  const D3 towardsB = arcTangent(A, B), towardsC = arcTangent(A, C);
  const double cosAlpha = dot(towardsB, towardsC), sinAlpha = length(cross(towardsB, towardsC));
  const double cosC = dot(A, B);  // cosine of the arc AB (the side opposite C)

  // First choose the sub-triangle A B C' of area u.x * area: the point C' on arc AC.
  // s, t: sine and cosine of (subArea - alpha).
  const double subArea = double(u.x) * std::max(0.0, solidAngle);
  const double sinSub = std::sin(subArea), cosSub = std::cos(subArea);
  const double s = sinSub * cosAlpha - cosSub * sinAlpha, t = cosSub * cosAlpha + sinSub * sinAlpha;
  const double uu = t - cosAlpha;
  const double vv = s + sinAlpha * cosC;
  const double denominator = (vv * s + uu * t) * sinAlpha;
  double q = denominator != 0 ? ((vv * t - uu * s) * cosAlpha - vv) / denominator : 1.0;
  q = std::clamp(q, -1.0, 1.0);
  const D3 cPrime = A * q + towardsC * std::sqrt(std::max(0.0, 1.0 - q * q));
  // Then a point on arc B C' with the cosine to B uniform in [cos(B C'), 1].
  const double z = 1.0 - double(u.y) * (1.0 - dot(cPrime, B));
  const D3 direction = B * z + arcTangent(B, cPrime) * std::sqrt(std::max(0.0, 1.0 - z * z));
  const D3 d = normalize(direction);
  return {float(d.x), float(d.y), float(d.z)};
}

}  // namespace twopass
