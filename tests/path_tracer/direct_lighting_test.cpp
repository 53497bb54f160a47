// Direct lighting against exact answers: a Lambertian receiver of albedo rho under
// irradiance E has radiance rho E / pi. A camera with a tiny field of view looks straight
// down at the receiver point, max depth 1 (emission + one bounce: direct light only).
#include <gtest/gtest.h>

#include <cmath>

#include "path_tracer/path_integrator.h"
#include "scene/render_scene.h"
#include "test_scenes.h"

namespace twopass {
namespace {

using test::diffuse;
using test::lookAt;
using test::meanChannel;

// Mean radiance of a 8 x 8 image of the receiver point seen from `height` above it.
double receiverRadiance(const SceneDescription& description, Vec3 receiver, float height, int spp, uint64_t seed = 1) {
  const RenderScene scene{SceneDescription(description)};
  // 0.002 rad from 0.05 m: the image covers 0.1 mm of floor, irradiance is flat there.
  const Camera camera = lookAt(receiver + Vec3(0, height, 0), {0, -1, 0}, {0, 0, 1}, 0.002f);
  PathTracerSettings settings;
  settings.width = settings.height = 8;
  settings.samplesPerPixel = spp;
  settings.maxDepth = 1;
  settings.seed = seed;
  return meanChannel(renderPathTraced(scene, camera, settings, CancelToken{}, nullptr).image, 0);
}

// REFERENCES.md: under the lamp centre of the Cornell box (blocks removed) E = 0.044632 L.
TEST(DirectLighting, CornellFloorUnderTheLampMatchesTheFormFactor) {
  const float lamp = 10.0f, rho = 0.5f;
  const double expected = rho * 0.044632 * lamp / kPi;
  const double measured = receiverRadiance(test::cornellBoxWithoutBlocks(Rgb(lamp), rho), {0.278f, 0, 0.2795f}, 0.05f, 256);
  EXPECT_NEAR(measured, expected, 0.01 * expected);
}

// Howell: differential element to a parallel 1 x 2 rectangle at distance 1, normal through
// a corner: F = 0.167375, E = pi L F.
TEST(DirectLighting, RectangleOverACornerMatchesHowellsFormula) {
  SceneDescription scene;
  const float lamp = 3.0f, rho = 0.8f;
  addQuad(scene, {-1, 0, -1}, {-1, 0, 3}, {2, 0, 3}, {2, 0, -1}, addMaterial(scene, diffuse(Rgb(rho))), "floor");
  // The emitter x in [0, 1], z in [0, 2] at y = 1, facing down.
  addQuad(scene, {1, 1, 0}, {1, 1, 2}, {0, 1, 2}, {0, 1, 0}, addMaterial(scene, diffuse(Rgb(0), Rgb(lamp))), "emitter");
  const double expected = rho * lamp * 0.167375;  // rho E / pi with E = pi L F
  EXPECT_NEAR(receiverRadiance(scene, {0, 0, 0}, 0.05f, 256), expected, 0.01 * expected);
}

// A one-sided emitter facing away from the receiver contributes nothing; double-sided it does.
TEST(DirectLighting, OneSidedEmitterLightsOnlyItsFront) {
  SceneDescription scene;
  addQuad(scene, {-1, 0, -1}, {-1, 0, 3}, {2, 0, 3}, {2, 0, -1}, addMaterial(scene, diffuse(Rgb(0.5f))), "floor");
  Material backwards = diffuse(Rgb(0), Rgb(3.0f));
  // Same rectangle as above but facing up, away from the floor.
  addQuad(scene, {0, 1, 0}, {0, 1, 2}, {1, 1, 2}, {1, 1, 0}, addMaterial(scene, backwards), "emitter");
  EXPECT_EQ(receiverRadiance(scene, {0, 0, 0}, 0.05f, 16), 0.0);
  scene.materials.back().doubleSided = true;
  const double expected = 0.5 * 3.0 * 0.167375;
  EXPECT_NEAR(receiverRadiance(scene, {0, 0, 0}, 0.05f, 256), expected, 0.01 * expected);
}

SceneDescription floorWithPunctual(const PunctualLight& light, float rho) {
  SceneDescription scene;
  addQuad(scene, {-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, addMaterial(scene, diffuse(Rgb(rho))), "floor");
  scene.lights.push_back(light);
  return scene;
}

// Point light: E = I cos(theta) / d^2 (deterministic: no noise but the pixel footprint).
TEST(DirectLighting, PointLightInverseSquareCosineLaw) {
  PunctualLight light;
  light.kind = PunctualKind::Point;
  light.position = {0.6f, 1.2f, -0.3f};
  light.intensity = Rgb(2.0f);
  const float rho = 0.7f;
  const double d2 = 0.6 * 0.6 + 1.2 * 1.2 + 0.3 * 0.3;
  const double expected = rho / kPi * 2.0 * (1.2 / std::sqrt(d2)) / d2;
  EXPECT_NEAR(receiverRadiance(floorWithPunctual(light, rho), {0, 0, 0}, 0.05f, 4), expected, 1e-3 * expected);
}

// Spot light: full intensity inside the inner cone, the glTF ramp between, nothing outside.
TEST(DirectLighting, SpotLightInsideRampAndOutsideItsCone) {
  PunctualLight spot;
  spot.kind = PunctualKind::Spot;
  spot.position = {0, 2, 0};
  spot.intensity = Rgb(5.0f);
  spot.innerConeAngle = 0.2f;
  spot.outerConeAngle = 0.4f;
  const float rho = 0.5f;
  auto expectedAt = [&](float angle, double falloff) {
    (void)angle;
    const double d2 = 4.0 / (std::cos(angle) * std::cos(angle));  // distance^2 to the floor point
    return rho / kPi * 5.0 * falloff * std::cos(angle) / d2;
  };
  auto floorPointAt = [&](float angle) { return Vec3(2.0f * std::tan(angle), 0, 0); };
  for (float tilt : {0.0f, 0.3f}) {  // tilted spots: the cone follows the direction
    spot.direction = normalize(Vec3(std::sin(tilt), -std::cos(tilt), 0));
    const SceneDescription scene = floorWithPunctual(spot, rho);
    // Angles from the vertical; the angle to the spot axis is (angle - tilt).
    for (float offAxis : {0.1f, 0.3f, 0.5f}) {
      const float angle = tilt + offAxis;
      const double t = (std::cos(offAxis) - std::cos(0.4)) / (std::cos(0.2) - std::cos(0.4));
      const double falloff = offAxis <= 0.2f ? 1.0 : (offAxis >= 0.4f ? 0.0 : t * t);
      const double expected = expectedAt(angle, falloff);
      const double measured = receiverRadiance(scene, floorPointAt(angle), 0.05f, 4);
      if (falloff == 0.0)
        EXPECT_EQ(measured, 0.0) << "tilt " << tilt << " off axis " << offAxis;
      else
        EXPECT_NEAR(measured, expected, 2e-3 * expected) << "tilt " << tilt << " off axis " << offAxis;
    }
  }
}

// Directional light of irradiance E (W/m^2) from 30 degrees off the normal: E cos / pi * rho.
TEST(DirectLighting, DirectionalLightCosineLaw) {
  PunctualLight sun;
  sun.kind = PunctualKind::Directional;
  sun.direction = normalize(Vec3(std::sin(0.5236f), -std::cos(0.5236f), 0));
  sun.intensity = Rgb(4.0f);
  const double expected = 0.6 / kPi * 4.0 * std::cos(0.5236);
  EXPECT_NEAR(receiverRadiance(floorWithPunctual(sun, 0.6f), {0.3f, 0, 0.2f}, 0.05f, 4), expected, 1e-3 * expected);
}

// The same Cornell setup with shadowing: a blocker between floor point and lamp removes
// the direct light completely.
TEST(DirectLighting, BlockerCastsAFullShadow) {
  SceneDescription scene = test::cornellBoxWithoutBlocks(Rgb(10.0f), 0.5f);
  addQuad(scene, {0.1f, 0.3f, 0.1f}, {0.1f, 0.3f, 0.45f}, {0.45f, 0.3f, 0.45f}, {0.45f, 0.3f, 0.1f},
          addMaterial(scene, diffuse(Rgb(0.5f))), "blocker");
  EXPECT_EQ(receiverRadiance(scene, {0.278f, 0, 0.2795f}, 0.05f, 16), 0.0);
}

}  // namespace
}  // namespace twopass
