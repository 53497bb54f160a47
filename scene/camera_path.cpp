#include "scene/camera_path.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "scene/scene_description.h"

namespace twopass {
namespace {

Vec3 unitOrZero(Vec3 v) {
  const float len = length(v);
  return std::isfinite(len) && len > 0 ? v / len : Vec3(0.0f);
}

void normalize4(double q[4]) {
  const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (len > 0)
    for (int c = 0; c < 4; ++c) q[c] /= len;
}

}  // namespace

void slerp(const double a[4], const double b[4], double s, double out[4]) {
  double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  double sign = 1;
  if (d < 0) {  // q and -q are one rotation: take the shorter arc
    sign = -1;
    d = -d;
  }
  double wa = 1 - s, wb = s;
  if (d < 0.9995) {
    const double angle = std::acos(d);
    const double sinAngle = std::sin(angle);
    wa = std::sin((1 - s) * angle) / sinAngle;
    wb = std::sin(s * angle) / sinAngle;
  }
  for (int c = 0; c < 4; ++c) out[c] = wa * a[c] + sign * wb * b[c];
  normalize4(out);
}

void KeyTrack::sample(double seconds, double* out) const {
  const size_t n = times.size();
  const size_t stride = interpolation == KeyInterpolation::CubicSpline ? 3 * size_t(components) : size_t(components);
  // A key's value: CubicSpline keeps (in-tangent, value, out-tangent) per key.
  const size_t valueOffset = interpolation == KeyInterpolation::CubicSpline ? size_t(components) : 0;
  auto value = [&](size_t key) { return values.data() + key * stride + valueOffset; };
  auto copyKey = [&](size_t key) { std::copy_n(value(key), components, out); };
  if (n == 0) return;
  if (!(seconds > times.front())) return copyKey(0);  // NaN too
  if (seconds >= times.back()) return copyKey(n - 1);
  // The interval [t_k, t_k+1) holding the time.
  const size_t k = size_t(std::upper_bound(times.begin(), times.end(), seconds) - times.begin()) - 1;
  const double interval = times[k + 1] - times[k];
  const double s = (seconds - times[k]) / interval;
  switch (interpolation) {
    case KeyInterpolation::Step: return copyKey(k);
    case KeyInterpolation::Linear:
      if (components == 4) return slerp(value(k), value(k + 1), s, out);
      for (int c = 0; c < components; ++c) out[c] = (1 - s) * value(k)[c] + s * value(k + 1)[c];
      return;
    case KeyInterpolation::CubicSpline: {
      const double s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      const double* outTangent = values.data() + k * stride + 2 * size_t(components);  // b_k
      const double* inTangent = values.data() + (k + 1) * stride;                      // a_k+1
      for (int c = 0; c < components; ++c)
        out[c] = h00 * value(k)[c] + h10 * interval * outTangent[c] + h01 * value(k + 1)[c] +
                 h11 * interval * inTangent[c];
      if (components == 4) normalize4(out);
      return;
    }
  }
}

Mat4d trsMatrix(const double translation[3], const double rotation[4], const double scale[3]) {
  const double len = std::sqrt(rotation[0] * rotation[0] + rotation[1] * rotation[1] + rotation[2] * rotation[2] +
                               rotation[3] * rotation[3]);
  const double qx = rotation[0] / len, qy = rotation[1] / len, qz = rotation[2] / len, qw = rotation[3] / len;
  const double rot[3][3] = {{1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)},
                            {2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)},
                            {2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)}};
  Mat4d m;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) m.at(row, col) = rot[row][col] * scale[col];  // T * R * S
    m.at(row, 3) = translation[row];
  }
  return m;
}

Mat4d NodeMotion::localAt(double seconds) const {
  if (fixedMatrix) return matrix;
  double t[3], r[4], s[3];
  std::copy_n(translation, 3, t);
  std::copy_n(rotation, 4, r);
  std::copy_n(scale, 3, s);
  if (translationKeys) translationKeys->sample(seconds, t);
  if (rotationKeys) rotationKeys->sample(seconds, r);
  if (scaleKeys) scaleKeys->sample(seconds, s);
  const double len2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
  if (!(len2 > 0)) std::fill_n(r, 4, std::nan(""));  // a degenerate pose, reported by the caller
  return trsMatrix(t, r, s);
}

Mat4d CameraPath::worldAt(double seconds) const {
  Mat4d world;
  for (const NodeMotion& node : chain) world = world * node.localAt(seconds);
  return world;
}

std::optional<Camera> placeCamera(const Camera& lens, const Mat4d& world) {
  Camera c = lens;
  c.position = world.transformPoint(Vec3(0.0f));
  c.forward = unitOrZero(world.transformVector(Vec3(0, 0, -1)));  // a camera looks along -Z of its node
  const Vec3 up = world.transformVector(Vec3(0, 1, 0));
  c.up = unitOrZero(up - c.forward * dot(up, c.forward));
  if (!isFinite(c.position) || isBlack(c.forward) || isBlack(c.up)) return std::nullopt;
  return c;
}

Camera cameraAt(const SceneDescription& scene, size_t index, double seconds) {
  const Camera& rest = scene.cameras.at(index);
  if (index >= scene.cameraPaths.size() || !scene.cameraPaths[index].animated()) return rest;
  const std::optional<Camera> placed = placeCamera(rest, scene.cameraPaths[index].worldAt(seconds));
  if (!placed) {
    std::ostringstream message;
    message << scene.sourceFile.string() << ": camera \"" << rest.name << "\" at " << seconds
            << " s: its animated transform is degenerate (zero scale, or not finite)";
    throw InputError(message.str());
  }
  return *placed;
}

}  // namespace twopass
