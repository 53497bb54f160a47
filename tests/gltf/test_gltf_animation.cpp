// Camera animation read from glTF: each interpolation sampled against poses worked out by
// hand (glTF 2.0, Appendix C), the chain of animated parents, the static-scene warning, and
// each malformed sampler refused naming its JSON path.
#include <cmath>
#include <numbers>

#include "gltf_test_util.h"
#include "scene/camera_path.h"

namespace twopass::gltf_test {
namespace {

constexpr double kTolerance = 1e-6;  // poses are computed in double, stored in float

// A triangle to render and one camera node; returns the builder, the camera node in `camera`.
GltfBuilder cameraScene(int& camera, json cameraNode = json::object()) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}, {"name", "floor"}});
  b.doc["cameras"] = json::array({json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.01}}}}});
  cameraNode["camera"] = 0;
  cameraNode["name"] = "cam";
  camera = b.addNode(cameraNode);
  return b;
}

int addFloats(GltfBuilder& b, const std::vector<float>& values, const char* type, size_t components) {
  return b.addAccessor(b.addView(values.data(), values.size() * 4), 5126, values.size() / components, type);
}

// One channel (and its sampler) animating `property` of `node`.
void animate(GltfBuilder& b, int node, const std::string& property, const std::string& interpolation,
             const std::vector<float>& times, const std::vector<float>& values) {
  const bool rotation = property == "rotation";
  const int input = addFloats(b, times, "SCALAR", 1);
  const int output = addFloats(b, values, rotation ? "VEC4" : "VEC3", rotation ? 4 : 3);
  if (!b.doc.contains("animations")) b.doc["animations"] = json::array({json{{"channels", json::array()}, {"samplers", json::array()}}});
  json& animation = b.doc["animations"][0];
  animation["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", interpolation}});
  animation["channels"].push_back({{"sampler", animation["samplers"].size() - 1}, {"target", {{"node", node}, {"path", property}}}});
}

SceneDescription load(const GltfBuilder& b, const std::string& stem) {
  return loadGltfScene(b.write(testFolder(), stem, Packing::Glb));
}

void expectVec(Vec3 actual, Vec3 expected, const std::string& what) {
  EXPECT_NEAR(actual.x, expected.x, kTolerance) << what;
  EXPECT_NEAR(actual.y, expected.y, kTolerance) << what;
  EXPECT_NEAR(actual.z, expected.z, kTolerance) << what;
}

void expectPose(const SceneDescription& s, double seconds, Vec3 position, Vec3 forward, Vec3 up = {0, 1, 0}) {
  const Camera c = cameraAt(s, 0, seconds);
  const std::string at = "at " + std::to_string(seconds) + " s";
  expectVec(c.position, position, "position " + at);
  expectVec(c.forward, forward, "forward " + at);
  expectVec(c.up, up, "up " + at);
}

const Vec3 kAhead{0, 0, -1};

TEST(GltfAnimation, LinearTranslationInterpolatesAndHoldsTheEnds) {
  int camera = 0;
  GltfBuilder b = cameraScene(camera, {{"translation", {9, 9, 9}}});
  animate(b, camera, "translation", "LINEAR", {0, 2}, {0, 0, 0, 4, 2, 0});
  const SceneDescription s = load(b, "linear");
  ASSERT_EQ(s.cameraPaths.size(), 1u);
  EXPECT_TRUE(s.cameraPaths[0].animated());
  EXPECT_EQ(s.cameraPaths[0].firstKeySeconds, 0);
  EXPECT_EQ(s.cameraPaths[0].lastKeySeconds, 2);
  expectVec(s.cameras[0].position, {9, 9, 9}, "the loaded camera is the node at rest");
  expectPose(s, 0.5, {1, 0.5, 0}, kAhead);
  expectPose(s, 1.5, {3, 1.5, 0}, kAhead);
  expectPose(s, -1, {0, 0, 0}, kAhead);  // before the first key: the first value
  expectPose(s, 7, {4, 2, 0}, kAhead);   // after the last: the last
  EXPECT_FALSE(hasWarningContaining(s, "animated"));
}

TEST(GltfAnimation, StepHoldsEachKeyUntilTheNext) {
  int camera = 0;
  GltfBuilder b = cameraScene(camera);
  animate(b, camera, "translation", "STEP", {0, 1, 2}, {0, 0, 0, 1, 0, 0, 5, 0, 0});
  const SceneDescription s = load(b, "step");
  expectPose(s, 0.999, {0, 0, 0}, kAhead);
  expectPose(s, 1, {1, 0, 0}, kAhead);
  expectPose(s, 1.5, {1, 0, 0}, kAhead);
  expectPose(s, 2, {5, 0, 0}, kAhead);
  expectPose(s, 10, {5, 0, 0}, kAhead);
}

// From no turn to 90 degrees about +Y: slerp turns at a constant rate, so at a quarter of
// the time the camera has turned 22.5 degrees (normalized lerp would give 21.6).
TEST(GltfAnimation, LinearRotationIsSlerpAlongTheShorterArc) {
  const float h = float(std::sqrt(0.5));
  for (const float sign : {1.0f, -1.0f}) {  // q and -q are one rotation: the same poses
    int camera = 0;
    GltfBuilder b = cameraScene(camera, {{"translation", {0, 1, 0}}});
    animate(b, camera, "rotation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, sign * h, 0, sign * h});
    const SceneDescription s = load(b, sign > 0 ? "slerp" : "slerp-negated");
    const double quarter = 22.5 * std::numbers::pi / 180;
    expectPose(s, 0.25, {0, 1, 0}, {-float(std::sin(quarter)), 0, -float(std::cos(quarter))});
    expectPose(s, 0.5, {0, 1, 0}, {-h, 0, -h});
    expectPose(s, 1, {0, 1, 0}, {-1, 0, 0});
  }
}

// x: v0 = 0, v1 = 2, out-tangent b0 = 3, in-tangent a1 = 0; y: only a1 = 1. Over the
// interval td = 2 the tangents count twice: p(s) = h00 v0 + h10 td b0 + h01 v1 + h11 td a1
// with h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2. At s = 1/2 (t = 1):
// x = 1/8 * 6 + 1/2 * 2 = 1.75, y = -1/8 * 2 = -0.25; at s = 1/4 (t = 0.5):
// x = 9/64 * 6 + 5/32 * 2 = 1.15625, y = -3/64 * 2 = -0.09375.
TEST(GltfAnimation, CubicSplineScalesItsTangentsByTheKeyInterval) {
  int camera = 0;
  GltfBuilder b = cameraScene(camera);
  animate(b, camera, "translation", "CUBICSPLINE", {0, 2},
          {/*a0*/ 7, 7, 7, /*v0*/ 0, 0, 0, /*b0*/ 3, 0, 0, /*a1*/ 0, 1, 0, /*v1*/ 2, 0, 0, /*b1*/ 7, 7, 7});
  const SceneDescription s = load(b, "cubic");
  expectPose(s, 1, {1.75f, -0.25f, 0}, kAhead);
  expectPose(s, 0.5, {1.15625f, -0.09375f, 0}, kAhead);
  expectPose(s, 0, {0, 0, 0}, kAhead);
  expectPose(s, 2, {2, 0, 0}, kAhead);
}

// The same Hermite weights on a rotation's components, then normalized: from identity with
// out-tangent 0 to 90 degrees about +Y with in-tangent 0, at s = 1/2 the components are the
// plain average (h00 = h01 = 1/2), i.e. 45 degrees.
TEST(GltfAnimation, CubicSplineRotationIsNormalized) {
  const float h = float(std::sqrt(0.5));
  int camera = 0;
  GltfBuilder b = cameraScene(camera);
  animate(b, camera, "rotation", "CUBICSPLINE", {0, 1},
          {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, /**/ 0, 0, 0, 0, 0, h, 0, h, 0, 0, 0, 0});
  const SceneDescription s = load(b, "cubic-rotation");
  expectPose(s, 0.5, {0, 0, 0}, {-h, 0, -h});
}

// A turntable: the parent turns (LINEAR rotation) and is scaled by 2 (one STEP key), the
// camera sits 1 m along the parent's +Z, and a fixed matrix above both lifts them by 1 m.
TEST(GltfAnimation, AnimatedParentsMoveTheCamera) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  b.doc["cameras"] = json::array({json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.01}}}}});
  const int lift = b.addNode({{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1}}, {"children", {1 + 1}}});
  const int turn = b.addNode({{"children", {3}}}, false);
  const int camera = b.addNode({{"camera", 0}, {"translation", {0, 0, 1}}}, false);
  ASSERT_EQ(lift, 1);
  ASSERT_EQ(turn, 2);
  ASSERT_EQ(camera, 3);
  const float h = float(std::sqrt(0.5));
  animate(b, turn, "rotation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, h, 0, h});
  animate(b, turn, "scale", "STEP", {0}, {2, 2, 2});
  const SceneDescription s = load(b, "turntable");
  expectPose(s, 0, {0, 1, 2}, kAhead);
  expectPose(s, 0.5, {2 * h, 1, 2 * h}, {-h, 0, -h});
  expectPose(s, 1, {2, 1, 0}, {-1, 0, 0});
}

TEST(GltfAnimation, AStillCameraIsTheLoadedOne) {
  int camera = 0;
  GltfBuilder b = cameraScene(camera, {{"translation", {1, 2, 3}}});
  const SceneDescription s = load(b, "still");
  ASSERT_EQ(s.cameraPaths.size(), 1u);
  EXPECT_FALSE(s.cameraPaths[0].animated());
  const Camera c = cameraAt(s, 0, 5);
  EXPECT_EQ(c.position, s.cameras[0].position);
  EXPECT_EQ(c.forward, s.cameras[0].forward);
}

TEST(GltfAnimation, MovingGeometryGivesOneStaticWarning) {
  int camera = 0;
  GltfBuilder b = cameraScene(camera);
  animate(b, 0, "translation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0});
  animate(b, 0, "rotation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0, 0, 1});
  animate(b, camera, "translation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0});
  const SceneDescription s = load(b, "moving-floor");
  size_t count = 0;
  for (const std::string& w : s.warnings)
    if (w.find("rendered static") != std::string::npos) {
      ++count;
      EXPECT_NE(w.find("/animations/0/channels/0, /animations/0/channels/1"), std::string::npos) << w;
      EXPECT_EQ(w.find("channels/2"), std::string::npos) << w;
    }
  EXPECT_EQ(count, 1u);
  expectVec(s.cameras[0].position, {0, 0, 0}, "at rest");
  expectPose(s, 0.5, {0.5f, 0, 0}, kAhead);
}

void expectRefused(const GltfBuilder& b, const std::string& stem, std::initializer_list<const char*> parts) {
  const std::string message = inputErrorOf([&] { load(b, stem); });
  for (const char* part : parts) EXPECT_NE(message.find(part), std::string::npos) << message << "\nlacks: " << part;
}

TEST(GltfAnimation, MalformedSamplersAreRefusedNamingThePlace) {
  int camera = 0;
  GltfBuilder b = cameraScene(camera);
  animate(b, camera, "translation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0, 2, 0, 0});
  expectRefused(b, "counts", {"/animations/0/samplers/0", "holds 3 elements, expected 2"});

  b = cameraScene(camera);
  animate(b, camera, "translation", "CUBICSPLINE", {0, 1}, {0, 0, 0, 1, 0, 0});
  expectRefused(b, "cubic-counts", {"/animations/0/samplers/0", "holds 2 elements, expected 6", "CUBICSPLINE"});

  b = cameraScene(camera);
  animate(b, camera, "translation", "LINEAR", {0, 1, 1}, {0, 0, 0, 1, 0, 0, 2, 0, 0});
  expectRefused(b, "times", {": /accessors/", "increase strictly", "time 2", "/animations/0/samplers/0"});

  b = cameraScene(camera);
  animate(b, camera, "translation", "LINEAR", {0, std::nanf("")}, {0, 0, 0, 1, 0, 0});
  expectRefused(b, "nan-time", {"keyframe time 1 is not finite"});

  b = cameraScene(camera);
  animate(b, camera, "translation", "LINEAR", {0, 1}, {0, 0, 0, 1, std::nanf(""), 0});
  expectRefused(b, "nan-value", {"element 1 is not finite", "/animations/0/samplers/0"});

  b = cameraScene(camera);
  animate(b, camera, "rotation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0, 0, 0});
  expectRefused(b, "zero-rotation", {"element 1 is a rotation of zero length"});

  b = cameraScene(camera);
  animate(b, camera, "translation", "QUADRATIC", {0, 1}, {0, 0, 0, 1, 0, 0});
  expectRefused(b, "interpolation", {"/animations/0/samplers/0/interpolation", "QUADRATIC"});

  b = cameraScene(camera);
  animate(b, camera, "translation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0});
  animate(b, camera, "translation", "STEP", {0, 1}, {0, 0, 0, 1, 0, 0});
  expectRefused(b, "twice", {"/animations/0/channels/1", "which /animations/0/channels/0 animates already"});

  b = cameraScene(camera);
  animate(b, camera, "rotation", "LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0, 0, 1});
  b.doc["accessors"].back()["type"] = "VEC3";
  b.doc["accessors"].back()["count"] = 2;
  expectRefused(b, "type", {"used as rotation keyframes", "VEC4"});
}

}  // namespace
}  // namespace twopass::gltf_test
