// Camera animation: the keyframed translation, rotation and scale of a camera's node and of
// its ancestors (glTF animation channels, as the loader keeps them), evaluated at a time. A
// frame of a batch is rendered from cameraAt(scene, camera, frame / fps).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/math.h"

namespace twopass {

struct Camera;
struct SceneDescription;

enum class KeyInterpolation : uint8_t { Step, Linear, CubicSpline };

// One property's keyframes, as a glTF animation sampler holds them: times in seconds,
// strictly increasing, and `components` values per key (3: translation or scale; 4: a
// rotation quaternion x, y, z, w). CubicSpline stores three elements per key, in order: the
// in-tangent a_k, the value v_k and the out-tangent b_k.
struct KeyTrack {
  KeyInterpolation interpolation = KeyInterpolation::Linear;
  int components = 3;
  std::vector<double> times;
  std::vector<double> values;  // times.size() * components, x3 for CubicSpline

  // The value at `seconds` into `out[0..components)`, as the glTF 2.0 specification says
  // (Appendix C): before the first key the first value, after the last the last value.
  // Step: the value of the last key at or before the time. Linear: linear interpolation,
  // for rotations spherical (slerp along the shorter arc). CubicSpline: the cubic Hermite
  // spline through v_k and v_k+1 with tangents b_k and a_k+1 scaled by the interval
  // t_k+1 - t_k; a rotation is normalized afterwards.
  void sample(double seconds, double* out) const;
};

// The rotation between unit quaternions a and b (x, y, z, w) at s in [0, 1] along the
// shorter arc, normalized lerp where they are nearly equal: the glTF specification's slerp.
void slerp(const double a[4], const double b[4], double s, double out[4]);

// T * R * S, glTF's order, with the quaternion normalized (it must not have zero length).
Mat4d trsMatrix(const double translation[3], const double rotation[4], const double scale[3]);

// One node of a camera's chain: a fixed matrix, or translation, rotation and scale each at
// rest or keyframed.
struct NodeMotion {
  bool fixedMatrix = false;
  Mat4d matrix;  // when fixedMatrix (glTF forbids animating a node given by a matrix)
  double translation[3] = {0, 0, 0};
  double rotation[4] = {0, 0, 0, 1};
  double scale[3] = {1, 1, 1};
  std::optional<KeyTrack> translationKeys, rotationKeys, scaleKeys;

  Mat4d localAt(double seconds) const;
};

// How one camera moves: the chain of nodes from the root of the scene down to the camera's
// node. Empty: the camera stands still (its pose is the loaded Camera's).
struct CameraPath {
  std::vector<NodeMotion> chain;
  double firstKeySeconds = 0, lastKeySeconds = 0;  // the span of its keyframes

  bool animated() const { return !chain.empty(); }
  Mat4d worldAt(double seconds) const;
};

// `lens` (name, field of view, aspect) placed by a node's world transform: at its origin,
// looking along its -Z with its +Y up. nullopt when the transform is degenerate (not finite,
// or collapsing -Z or +Y).
std::optional<Camera> placeCamera(const Camera& lens, const Mat4d& world);

// Camera `index` of the scene at `seconds`: as loaded when it is not animated. Throws
// InputError naming the file, the camera and the time when the pose there is degenerate.
Camera cameraAt(const SceneDescription& scene, size_t index, double seconds);

}  // namespace twopass
