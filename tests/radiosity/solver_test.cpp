// Progressive refinement against closed forms: the furnace, Howell's form factors, the
// energy balance, the shooting order, determinism across thread counts.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "radiosity_test_scenes.h"

namespace twopass {
namespace {

using namespace radiositytest;

// A black emitter (radiance 1) and a black receiver: each emitter element is shot once and
// nothing comes back, so absorbed / emitted is the form factor emitter -> receiver.
double rayCastFormFactor(SceneDescription d, float elementSize) {
  const RenderScene scene(std::move(d));
  RadiositySettings settings;
  settings.elementSize = elementSize;
  settings.unshotFraction = 1e-9;
  const RadiositySolution solution = solveRadiosity(scene, settings);
  EXPECT_EQ(solution.statistics.unshotPower, 0.0);
  return solution.statistics.absorbedPower / solution.statistics.emittedPower;
}

TEST(RadiosityFormFactors, OpposedUnitSquaresAtGapOneMatchHowell) {
  SceneDescription d;
  const uint32_t lamp = addMaterial(d, diffuse(Rgb(0.0f), Rgb(1.0f)));
  const uint32_t black = addMaterial(d, diffuse(Rgb(0.0f)));
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, lamp, "emitter");       // faces +z
  addQuad(d, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, black, "receiver");    // faces -z
  const double exact = formFactorOpposed(1, 1, 1);
  ASSERT_NEAR(exact, 0.199825, 1e-6);
  const double f = rayCastFormFactor(d, 0.1f);
  EXPECT_NEAR(f, exact, 0.01 * exact);  // measured 0.200252 (+0.2%)
}

TEST(RadiosityFormFactors, PerpendicularRectanglesSharingAnEdgeMatchHowell) {
  // l = 2 along x, the emitter w = 1 deep (the floor, facing +y), the receiver h = 3 high
  // (the wall z = 0, facing +z).
  SceneDescription d;
  const uint32_t lamp = addMaterial(d, diffuse(Rgb(0.0f), Rgb(1.0f)));
  const uint32_t black = addMaterial(d, diffuse(Rgb(0.0f)));
  addQuad(d, {0, 0, 0}, {0, 0, 1}, {2, 0, 1}, {2, 0, 0}, lamp, "emitter");
  addQuad(d, {0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}, black, "receiver");
  const double exact = formFactorPerpendicular(2, 1, 3);
  ASSERT_NEAR(exact, 0.308140, 1e-5);
  // The shared edge is where vertex sampling errs most: there the irradiance is 0 (the
  // emitter is seen edge on), which the boundary vertices' receive points avoid.
  const double f = rayCastFormFactor(d, 0.1f);
  EXPECT_NEAR(f, exact, 0.01 * exact);  // measured 0.306943 (-0.4%)
}

RadiositySolution furnace(const std::string& file, double unshot, float elementSize) {
  const RenderScene scene(libraryScene(file));
  RadiositySettings settings;
  settings.elementSize = elementSize;
  settings.unshotFraction = unshot;
  return solveRadiosity(scene, settings);
}

TEST(RadiosityFurnace, EveryVertexReachesEOverOneMinusRhoOnceUnshotIsSmall) {
  // rho 0.5, E = pi: B = 2 pi everywhere facing the air (the front sides).
  const RadiositySolution s = furnace("scenes/furnace/furnace-0.5.gltf", 1e-3, 0.6f);
  const double expected = kPi / (1 - 0.5);
  double worst = 0, meanError = 0;
  size_t count = 0;
  for (uint32_t e = 0; e < s.mesh.elements().size(); ++e)
    for (int k = 0; k < 3; ++k) {
      const double b = s.vertexRadiosity(e, k, 0).y;
      worst = std::max(worst, std::fabs(b / expected - 1));
      meanError += b / expected - 1;
      ++count;
    }
  meanError /= double(count);
  // The room's corners, where three planes meet and a vertex's value stands for elements
  // whose light falls steeply towards the corner, set the worst vertex (measured -6.3% with
  // 0.6 m elements, 824 elements; -9.1% with 0.5 m); the mean is within the unshot fraction
  // and the form factors' closure (measured -0.8%).
  EXPECT_LT(worst, 0.10) << "mean " << meanError;
  EXPECT_LT(std::fabs(meanError), 0.01);
  EXPECT_LE(s.statistics.unshotFraction(), 1e-3);
}

TEST(RadiosityEnergy, EmittedEqualsAbsorbedPlusUnshotPlusLostToFloatPrecision) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  RadiositySettings settings;
  settings.elementSize = 0.08f;
  settings.maxShots = 150;
  const RadiositySolution s = solveRadiosity(scene, settings);
  const RadiosityStatistics& st = s.statistics;
  ASSERT_EQ(st.shots, 150u);
  EXPECT_NEAR(st.absorbedPower + st.unshotPower + st.lostPower, st.emittedPower, 1e-5 * st.emittedPower);
  // The unshot total kept incrementally is the sum of the elements' unshot powers.
  double unshot = 0;
  for (const Rgb& u : s.unshot) unshot += sumComponents(u);
  EXPECT_NEAR(unshot, st.unshotPower, 1e-5 * st.emittedPower);
  // The box is open at the front: some light leaves it, none is made.
  EXPECT_GT(st.lostPower, 0.0);
}

TEST(RadiosityEnergy, AClosedFurnaceLosesAlmostNothing) {
  const RadiositySolution s = furnace("scenes/furnace/furnace-0.8.gltf", 0.2, 0.6f);
  // Only the form factors' closure error: their sum from a shooter over the enclosure is 1
  // (measured: 0.75% of the shot power lost).
  EXPECT_LT(std::fabs(s.statistics.lostPower), 0.01 * s.statistics.shotPower);
  EXPECT_GT(s.statistics.shotPower, s.statistics.emittedPower);  // light bounces: more is shot than emitted
}

TEST(RadiosityOrder, EachShooterHoldsTheLargestUnshotPowerWhenItIsPicked) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  RadiositySettings settings;
  settings.elementSize = 0.1f;
  RadiositySolver solver(scene, settings);
  for (int shot = 0; shot < 60; ++shot) {
    float largest = 0;
    for (const Rgb& u : solver.solution().unshot) largest = std::max(largest, sumComponents(u));
    ASSERT_EQ(solver.largestUnshot(), largest);
    const std::optional<RadiosityShot> s = solver.shootNext();
    ASSERT_TRUE(s);
    EXPECT_EQ(sumComponents(s->power), largest) << "shot " << shot;
    // The first shots drain the lamp: its elements are the only emitters.
    if (shot == 0) {
      EXPECT_TRUE(scene.material(solver.solution().mesh.elements()[s->element].triangle).isEmissive());
    }
  }
}

// A point light of intensity I at height h over the centre of a black 2a x 2a floor.
SceneDescription pointLightOverFloor(float intensity, float a, float h) {
  SceneDescription d;
  const uint32_t black = addMaterial(d, diffuse(Rgb(0.0f)));
  addQuad(d, {-a, 0, -a}, {-a, 0, a}, {a, 0, a}, {a, 0, -a}, black, "floor");  // faces +y
  PunctualLight bulb;
  bulb.name = "bulb";
  bulb.kind = PunctualKind::Point;
  bulb.position = {0, h, 0};
  bulb.intensity = Rgb(intensity);
  d.lights.push_back(bulb);
  return d;
}

TEST(RadiosityPunctual, APointLightGivesEveryVertexICosOverRSquaredAndTheFloorItsSolidAngle) {
  const float intensity = 2, a = 1, h = 1;
  const RenderScene scene(pointLightOverFloor(intensity, a, h));
  RadiositySettings settings;
  settings.elementSize = 0.1f;
  settings.unshotFraction = 1e-9;
  const RadiositySolution s = solveRadiosity(scene, settings);
  ASSERT_EQ(s.statistics.shots, 1u);  // the bulb; the black floor keeps nothing to shoot
  // Inside the floor's mesh a vertex receives at itself: E = I h / r^3 exactly.
  const std::vector<Vec3>& positions = s.mesh.positions();
  size_t checked = 0;
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3 p = positions[v];
    if (std::fabs(p.x) > a - 1e-3f || std::fabs(p.z) > a - 1e-3f) continue;
    const float r = length(Vec3{0, h, 0} - p);
    EXPECT_NEAR(s.irradiance[2 * v].y, intensity * h / (r * r * r), 1e-5f) << v;
    EXPECT_EQ(s.irradiance[2 * v + 1].y, 0.0f);  // the back side sees nothing
    ++checked;
  }
  EXPECT_GT(checked, 300u);
  // The floor receives I x its solid angle, 4 asin(a^2 / (a^2 + h^2)) = 2 pi / 3; the rest
  // of the bulb's 4 pi I is lost. Measured +0.10% (the mean of vertex values per element).
  const double exact = 3 * intensity * 4 * std::asin(a * a / (a * a + h * h));
  EXPECT_NEAR(s.statistics.absorbedPower, exact, 0.005 * exact);
  EXPECT_NEAR(s.statistics.emittedPower, 3 * intensity * 4 * kPi, 1e-4 * s.statistics.emittedPower);
  EXPECT_NEAR(s.statistics.absorbedPower + s.statistics.lostPower, s.statistics.emittedPower,
              1e-5 * s.statistics.emittedPower);
}

TEST(RadiosityPunctual, ALightIsShotOnceWhenItHoldsTheLargestUnshotPower) {
  // The Cornell box's lamp and a spot light under its ceiling, shining down.
  SceneDescription d = libraryScene("scenes/cornell-box/cornell-box.gltf");
  PunctualLight spot;
  spot.name = "spot";
  spot.kind = PunctualKind::Spot;
  spot.position = {0.278f, 0.5f, 0.278f};
  spot.direction = {0, -1, 0};
  spot.intensity = Rgb(0.5f);
  spot.outerConeAngle = 0.5f;
  d.lights.push_back(spot);
  const RenderScene scene(std::move(d));
  RadiositySettings settings;
  settings.elementSize = 0.1f;
  RadiositySolver solver(scene, settings);
  ASSERT_EQ(solver.unshotLights().size(), 1u);
  const float spotPower = sumComponents(solver.unshotLights()[0].second);
  bool spotShot = false;
  for (int shot = 0; shot < 40; ++shot) {
    float largest = 0;
    for (const Rgb& u : solver.solution().unshot) largest = std::max(largest, sumComponents(u));
    if (!solver.unshotLights().empty()) largest = std::max(largest, spotPower);
    ASSERT_EQ(solver.largestUnshot(), largest);
    const std::optional<RadiosityShot> s = solver.shootNext();
    ASSERT_TRUE(s);
    EXPECT_EQ(sumComponents(s->power), largest) << "shot " << shot;
    if (s->light >= 0) {
      EXPECT_FALSE(spotShot);
      spotShot = true;
      EXPECT_EQ(sumComponents(s->power), spotPower);
    }
  }
  EXPECT_TRUE(spotShot);
  EXPECT_TRUE(solver.unshotLights().empty());
  const RadiosityStatistics& st = solver.solution().statistics;
  EXPECT_NEAR(st.absorbedPower + st.unshotPower + st.lostPower, st.emittedPower, 1e-5 * st.emittedPower);
}

TEST(RadiosityDeterminism, OneAndTwoThreadsGiveBitIdenticalSolutions) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  RadiositySettings settings;
  settings.elementSize = 0.1f;
  settings.maxShots = 40;
  const auto solve = [&](int threads) {
    tbb::task_arena arena(threads);
    return arena.execute([&] { return solveRadiosity(scene, settings); });
  };
  const RadiositySolution one = solve(1), two = solve(2);
  ASSERT_EQ(one.irradiance.size(), two.irradiance.size());
  for (size_t i = 0; i < one.irradiance.size(); ++i) ASSERT_EQ(one.irradiance[i], two.irradiance[i]) << i;
  for (size_t i = 0; i < one.unshot.size(); ++i) ASSERT_EQ(one.unshot[i], two.unshot[i]) << i;
  EXPECT_EQ(one.statistics.absorbedPower, two.statistics.absorbedPower);
}

TEST(RadiositySettings, BadValuesAreRefusedByName) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  RadiositySettings settings;
  settings.unshotFraction = 0;
  EXPECT_THROW(RadiositySolver(scene, settings), InputError);
  settings = {};
  settings.shooterSamples = 0;
  EXPECT_THROW(RadiositySolver(scene, settings), InputError);
  settings = {};
  settings.elementSize = -1;
  EXPECT_THROW(RadiositySolver(scene, settings), InputError);
}

}  // namespace
}  // namespace twopass
