// Form factors measured by pass-1 particles against Howell's closed forms, and the energy
// balance of a solve (emitted = absorbed + escaped + still unshot).
#include <gtest/gtest.h>

#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"

namespace twopass {
namespace {

using pass1test::diffuse;

// Emitter (object 0, radiance 1/pi: exitance 1 W/m^2 per channel, black) and a grey
// receiver (object 1): after the first iteration the fraction of the emitted power the
// receiver got is the form factor. (A black receiver would be lumped into a cluster by
// the oracle, rightly for radiosity, but its irradiance would then be a cluster average.)
double measuredFormFactor(SceneDescription d, uint64_t particles) {
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = particles;
  settings.particlesPerIteration = particles;
  settings.seed = 7;
  settings.maxIterations = 1;
  const Pass1Solution solution = solvePass1(scene, settings);
  return pass1test::receivedPower(solution, scene.description(), 1) / solution.statistics.emittedPower;
}

SceneDescription emitterAndReceiver() {
  SceneDescription d;
  addMaterial(d, diffuse(Rgb(0.0f), Rgb(kInvPi)));
  addMaterial(d, diffuse(Rgb(0.5f)));
  return d;
}

// 1e6 particles: the binomial standard error of F ~ 0.2 is 0.2%, so 1% is 5 sigma.
constexpr uint64_t kParticles = 1'000'000;

TEST(Pass1FormFactor, OpposedUnitSquaresAtGapOne) {
  SceneDescription d = emitterAndReceiver();
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, "emitter");    // faces +z
  addQuad(d, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, 1, "receiver");   // faces -z
  EXPECT_NEAR(pass1test::formFactorOpposed(1, 1, 1), 0.199825, 1e-6);
  EXPECT_NEAR(measuredFormFactor(std::move(d), kParticles), 0.199825, 0.01 * 0.199825);
}

TEST(Pass1FormFactor, OpposedTwoByOneAtHalf) {
  SceneDescription d = emitterAndReceiver();
  addQuad(d, {0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}, 0, "emitter");
  addQuad(d, {0, 0, 0.5f}, {0, 1, 0.5f}, {2, 1, 0.5f}, {2, 0, 0.5f}, 1, "receiver");
  EXPECT_NEAR(measuredFormFactor(std::move(d), kParticles), 0.508989, 0.01 * 0.508989);
}

TEST(Pass1FormFactor, PerpendicularUnitSquaresSharingAnEdge) {
  SceneDescription d = emitterAndReceiver();
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, "emitter");   // z = 0, faces +z
  addQuad(d, {0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, 1, "receiver");  // x = 0, faces +x
  EXPECT_NEAR(measuredFormFactor(std::move(d), kParticles), 0.200044, 0.01 * 0.200044);
}

TEST(Pass1FormFactor, PerpendicularTwoByOneToTwoByThree) {
  SceneDescription d = emitterAndReceiver();
  // Shared edge l = 2 along y; emitter w = 1 along x, receiver h = 3 along z.
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0}, 0, "emitter");
  addQuad(d, {0, 0, 0}, {0, 2, 0}, {0, 2, 3}, {0, 0, 3}, 1, "receiver");
  EXPECT_NEAR(measuredFormFactor(std::move(d), kParticles), 0.308140, 0.01 * 0.308140);
}

TEST(Pass1Energy, EmittedEqualsAbsorbedPlusEscapedPlusUnshot) {
  // The open Cornell box (light escapes through the front) with a mirror and a glass pane,
  // so escape, diffuse absorption and specular absorption all occur.
  SceneDescription d = pass1test::cornellBox(true);
  Material mirror;
  mirror.kind = MaterialKind::Mirror;
  mirror.baseColor = Rgb(0.9f);
  const uint32_t m = addMaterial(d, mirror);
  addQuad(d, {0.1f, 0.1f, 0.55f}, {0.1f, 0.4f, 0.55f}, {0.45f, 0.4f, 0.55f}, {0.45f, 0.1f, 0.55f}, m, "mirror");
  Material glass;
  glass.kind = MaterialKind::Dielectric;
  glass.baseColor = Rgb(0.95f, 0.9f, 0.8f);
  glass.ior = 1.5f;
  const uint32_t g = addMaterial(d, glass);
  addQuad(d, {0.05f, 0.45f, 0.1f}, {0.5f, 0.45f, 0.1f}, {0.5f, 0.45f, 0.4f}, {0.05f, 0.45f, 0.4f}, g, "glass");
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 600'000;
  settings.particlesPerIteration = 100'000;
  const Pass1Solution s = solvePass1(scene, settings);
  const Pass1Statistics& st = s.statistics;
  EXPECT_GT(st.escapedPower, 0.05 * st.emittedPower);
  EXPECT_GT(st.absorbedPower, 0.3 * st.emittedPower);
  EXPECT_GT(st.incrementalIterations, 3u);
  // Double sums of float deposits: equal to rounding.
  EXPECT_NEAR(st.absorbedPower + st.escapedPower + st.unshotPower, st.emittedPower, 1e-5 * st.emittedPower);
}

}  // namespace
}  // namespace twopass

namespace twopass {
namespace {

// Punctual lights shoot by their own distributions: a point light at height 1 above the
// centre of a 2 x 2 square sends it the fraction Omega / (4 pi) = 4 asin(1/2) / (4 pi) = 1/6;
// a directional light straight down delivers E x area to a unit square.
TEST(Pass1PunctualLights, PointAndDirectionalLightsDeliverTheirAnalyticPower) {
  for (PunctualKind kind : {PunctualKind::Point, PunctualKind::Directional}) {
    SceneDescription d;
    addMaterial(d, diffuse(Rgb(0.5f)));
    const float half = kind == PunctualKind::Point ? 1.0f : 0.5f;
    addQuad(d, {-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}, 0, "floor");  // faces +y
    PunctualLight light;
    light.kind = kind;
    light.position = {0, 1, 0};
    light.direction = {0, -1, 0};
    light.intensity = Rgb(2.0f);
    d.lights.push_back(light);
    RenderScene scene(std::move(d));
    Pass1Settings settings;
    settings.particles = 1'000'000;
    settings.particlesPerIteration = 1'000'000;
    settings.maxIterations = 1;
    const Pass1Solution s = solvePass1(scene, settings);
    const double received = pass1test::receivedPower(s, scene.description(), 0);
    if (kind == PunctualKind::Point) {
      EXPECT_NEAR(s.statistics.emittedPower, 3 * 4 * kPi * 2.0, 1e-3);  // 4 pi I, three channels
      EXPECT_NEAR(received / s.statistics.emittedPower, 1.0 / 6.0, 0.01 / 6.0);
    } else {
      EXPECT_NEAR(received, 3 * 2.0 * 1.0, 0.01 * 6.0);  // E x 1 m^2, three channels
    }
  }
}

}  // namespace
}  // namespace twopass
