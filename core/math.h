// Small vector math shared by every module. Float for rendering data; the loader
// composes node transforms in double (Mat4d) before flattening to world space.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace twopass {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

struct Vec2 {
  float x = 0, y = 0;
  constexpr Vec2() = default;
  constexpr Vec2(float x_, float y_) : x(x_), y(y_) {}
  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(float s) const { return {x * s, y * s}; }
};

struct Vec3 {
  float x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3(float s) : x(s), y(s), z(s) {}
  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator+(Vec3 o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(Vec3 o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator*(Vec3 o) const { return {x * o.x, y * o.y, z * o.z}; }
  constexpr Vec3 operator/(Vec3 o) const { return {x / o.x, y / o.y, z / o.z}; }
  constexpr Vec3 operator*(float s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(float s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3& operator+=(Vec3 o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3& operator-=(Vec3 o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3& operator*=(Vec3 o) { x *= o.x; y *= o.y; z *= o.z; return *this; }
  constexpr Vec3& operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
  constexpr Vec3& operator/=(float s) { x /= s; y /= s; z /= s; return *this; }
  constexpr bool operator==(const Vec3&) const = default;
};
constexpr Vec3 operator*(float s, Vec3 v) { return v * s; }

// Linear RGB radiometric quantity (radiance, power, reflectance).
using Rgb = Vec3;

constexpr float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 v) { return std::sqrt(dot(v, v)); }
constexpr float lengthSquared(Vec3 v) { return dot(v, v); }
inline Vec3 normalize(Vec3 v) { return v / length(v); }
constexpr Vec3 min(Vec3 a, Vec3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
constexpr Vec3 max(Vec3 a, Vec3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
constexpr float maxComponent(Vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }
constexpr float sumComponents(Vec3 v) { return v.x + v.y + v.z; }
// Rec.709 luminance of linear RGB: used for importance (light power, Russian roulette).
constexpr float luminance(Rgb c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
inline bool isFinite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
constexpr bool isBlack(Rgb c) { return c.x == 0 && c.y == 0 && c.z == 0; }

struct Bounds3 {
  Vec3 lower{kInfinity};
  Vec3 upper{-kInfinity};
  constexpr void extend(Vec3 p) { lower = min(lower, p); upper = max(upper, p); }
  constexpr void extend(const Bounds3& b) { lower = min(lower, b.lower); upper = max(upper, b.upper); }
  constexpr bool empty() const { return lower.x > upper.x || lower.y > upper.y || lower.z > upper.z; }
  constexpr Vec3 center() const { return (lower + upper) * 0.5f; }
  constexpr Vec3 diagonal() const { return upper - lower; }
};

// Orthonormal basis around a unit normal (Duff et al. 2017, branchless).
struct Frame {
  Vec3 s, t, n;
  Frame() = default;
  explicit Frame(Vec3 normal) : n(normal) {
    const float sign = std::copysign(1.0f, normal.z);
    const float a = -1.0f / (sign + normal.z);
    const float b = normal.x * normal.y * a;
    s = {1.0f + sign * normal.x * normal.x * a, sign * b, -sign * normal.x};
    t = {b, sign + normal.y * normal.y * a, -normal.y};
  }
  Vec3 toLocal(Vec3 v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3 toWorld(Vec3 v) const { return s * v.x + t * v.y + n * v.z; }
};

// Column-major 4x4 affine transform in double precision (glTF's convention).
struct Mat4d {
  double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  double at(int row, int col) const { return m[col * 4 + row]; }
  double& at(int row, int col) { return m[col * 4 + row]; }
  Mat4d operator*(const Mat4d& o) const {
    Mat4d r;
    for (int c = 0; c < 4; ++c)
      for (int rr = 0; rr < 4; ++rr) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += at(rr, k) * o.at(k, c);
        r.at(rr, c) = s;
      }
    return r;
  }
  Vec3 transformPoint(Vec3 p) const {
    return {float(at(0, 0) * p.x + at(0, 1) * p.y + at(0, 2) * p.z + at(0, 3)),
            float(at(1, 0) * p.x + at(1, 1) * p.y + at(1, 2) * p.z + at(1, 3)),
            float(at(2, 0) * p.x + at(2, 1) * p.y + at(2, 2) * p.z + at(2, 3))};
  }
  Vec3 transformVector(Vec3 v) const {
    return {float(at(0, 0) * v.x + at(0, 1) * v.y + at(0, 2) * v.z),
            float(at(1, 0) * v.x + at(1, 1) * v.y + at(1, 2) * v.z),
            float(at(2, 0) * v.x + at(2, 1) * v.y + at(2, 2) * v.z)};
  }
  // Determinant of the upper-left 3x3 (negative: the transform mirrors, flip winding).
  double determinant3() const {
    return at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
           at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0)) +
           at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
  }
  // Transforms a normal by the inverse transpose of the upper-left 3x3 (cofactor matrix,
  // scaled by the determinant's sign so orientation is kept; the caller normalizes).
  Vec3 transformNormal(Vec3 n) const {
    const double c00 = at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1);
    const double c01 = at(1, 2) * at(2, 0) - at(1, 0) * at(2, 2);
    const double c02 = at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0);
    const double c10 = at(0, 2) * at(2, 1) - at(0, 1) * at(2, 2);
    const double c11 = at(0, 0) * at(2, 2) - at(0, 2) * at(2, 0);
    const double c12 = at(0, 1) * at(2, 0) - at(0, 0) * at(2, 1);
    const double c20 = at(0, 1) * at(1, 2) - at(0, 2) * at(1, 1);
    const double c21 = at(0, 2) * at(1, 0) - at(0, 0) * at(1, 2);
    const double c22 = at(0, 0) * at(1, 1) - at(0, 1) * at(1, 0);
    const double s = determinant3() < 0 ? -1.0 : 1.0;
    return {float(s * (c00 * n.x + c01 * n.y + c02 * n.z)),
            float(s * (c10 * n.x + c11 * n.y + c12 * n.z)),
            float(s * (c20 * n.x + c21 * n.y + c22 * n.z))};
  }
};

}  // namespace twopass
