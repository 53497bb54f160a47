// Pass 1 against analytic radiosity: the white furnace, light found only through a mirror,
// the refinement oracle's bounds, and determinism across thread counts.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>

#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"

namespace twopass {
namespace {

using pass1test::diffuse;

struct FurnaceCase {
  float albedo;
  float eps;
};

class Pass1Furnace : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(Pass1Furnace, RadiosityIsEmissionOverOneMinusAlbedo) {
  const float rho = GetParam().albedo;
  const float exitance = 1.0f;
  SceneDescription d;
  addMaterial(d, diffuse(Rgb(rho), Rgb(exitance * kInvPi)));
  addBox(d, {0, 0, 0}, {1, 1, 1}, 0, true, "room");
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 3'000'000;
  settings.particlesPerIteration = 200'000;
  settings.seed = 3;
  settings.eps = GetParam().eps;
  const Pass1Solution s = solvePass1(scene, settings);
  const double expected = exitance / (1.0 - rho);

  double weighted = 0, area = 0, zSquares = 0, worstZ = 0, worstArea = 0;
  size_t leaves = 0;
  const auto& elements = s.hierarchy.elements();
  const double totalArea = 6.0;
  for (uint32_t e = 0; e < elements.size(); ++e) {
    // Front sides are the enclosure; a back side exists only if a stray particle (one in
    // millions, through an edge) reached it.
    if (!elements[e].isLeaf() || elements[e].backSide) continue;
    ++leaves;
    const double b = s.radiosity[e].x;
    weighted += b * elements[e].area;
    area += elements[e].area;
    EXPECT_EQ(s.radiosity[e].x, s.radiosity[e].y);  // grey in, grey out
    // The leaf's error in standard errors: its hits are Poisson with mean N A / A_total
    // (uniform irradiance; every particle of an iteration carries the same power), so the
    // reflected part rho B of its value has relative sigma 1 / sqrt(hits).
    const double hits = double(s.statistics.particles) * elements[e].area / totalArea;
    const double z = (b / expected - 1.0) / (rho / std::sqrt(hits));
    zSquares += z * z;
    if (std::fabs(z) > worstZ) worstZ = std::fabs(z), worstArea = elements[e].area;
  }
  // The closed furnace loses no power, so the mean is exact but for the light still unshot
  // when the incremental phase ends (Pass1Settings::incrementalUnshotFraction).
  EXPECT_NEAR(weighted / area, expected, 0.001 * expected) << area << " m^2 of leaves";
  // Every leaf within 5 sigma, and the leaves' mean squared z (a chi-square over the number of
  // leaves) no larger than noise allows: a bias along edges or corners, or noise beyond the
  // hit count's, fails it.
  EXPECT_LT(worstZ, 5.0) << leaves << " leaves, worst of area " << worstArea;
  EXPECT_LT(zSquares / double(leaves), 1.3) << leaves << " leaves, " << s.statistics.incrementalIterations
                                            << " incremental of " << s.statistics.iterations << " iterations";

  // The oracle never splits an element whose power bound is already below eps Phi_max:
  // E_est <= B_src (the form-factor estimate is below 1), B_src <= max B, so every split
  // parent had area >= eps Phi_max / (pi rho max B). 10% slack for the noise in max B.
  const double phiMax = exitance * 6.0;
  const double smallestSplit = settings.eps * phiMax / (kPi * rho * expected * 1.1);
  for (uint32_t e = 0; e < elements.size(); ++e) {
    if (!elements[e].isLeaf()) {
      EXPECT_GE(elements[e].area, smallestSplit);
    }
  }
}

// 3e6 particles, 2e5 per iteration: at rho 0.9 the incremental phase takes about 2e6 of
// them, so it finishes and the mean is a test of the light left unshot at its end (0.1%
// allowed; with the old 1% threshold the mean came out -0.15% at rho 0.5 and -0.84% at rho
// 0.9, now -0.02% and -0.08%). Per leaf (2600-9400 leaves at eps 5e-4, 400-2300 at 5e-3),
// measured: mean z^2 1.03 / 0.74 / 0.94 / 0.43 and worst |z| 3.7 / 3.6 / 3.0 / 2.8 in the order
// below. (Before leaf densities (pass1_hmcr/deposit_mix.h) the tolerance was 30-60% of the
// value per leaf: pooled deposits had no per-leaf error model.)
INSTANTIATE_TEST_SUITE_P(Albedos, Pass1Furnace,
                         ::testing::Values(FurnaceCase{0.5f, 5e-4f}, FurnaceCase{0.9f, 5e-4f}, FurnaceCase{0.5f, 5e-3f},
                                           FurnaceCase{0.9f, 5e-3f}));

TEST(Pass1Mirror, LightReachesAWallOnlyThroughAMirror) {
  // Emitter E = [0,1]x[0,1] and receiver R = [1,2]x[0,1], both in the plane z = 0 facing
  // +z: they cannot see each other. A mirror at z = 0.25 facing them shows R's image at
  // gap 0.5, offset by one: F(E -> R') = F(2x1 opposed at 0.5) - F(1x1 opposed at 0.5).
  SceneDescription d;
  addMaterial(d, diffuse(Rgb(0.0f), Rgb(kInvPi)));
  addMaterial(d, diffuse(Rgb(0.5f)));
  Material mirror;
  mirror.kind = MaterialKind::Mirror;
  mirror.baseColor = Rgb(1.0f);
  addMaterial(d, mirror);
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, "emitter");
  addQuad(d, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, 1, "receiver");
  addQuad(d, {-3, -3, 0.25f}, {-3, 4, 0.25f}, {5, 4, 0.25f}, {5, -3, 0.25f}, 2, "mirror");  // faces -z
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 1'000'000;
  settings.particlesPerIteration = 1'000'000;
  settings.maxIterations = 1;
  const Pass1Solution s = solvePass1(scene, settings);
  const double expected = pass1test::formFactorOpposed(2, 1, 0.5) - pass1test::formFactorOpposed(1, 1, 0.5);
  EXPECT_NEAR(pass1test::formFactorOpposed(2, 1, 0.5), 0.508989, 1e-6);
  const double measured = pass1test::receivedPower(s, scene.description(), 1) / s.statistics.emittedPower;
  // Binomial standard error at F ~ 0.09 and 1e6 particles: 0.3%; 2% is ~6 sigma.
  EXPECT_NEAR(measured, expected, 0.02 * expected);
  // Every link arriving on the receiver came through the mirror.
  size_t links = 0;
  for (const Link& l : s.links.all()) {
    if (l.receiver.kind() != ElementKind::Surface) continue;
    const uint32_t patch = s.hierarchy.elements()[l.receiver.index()].patch;
    if (patch != s.hierarchy.patchOfTriangle(scene.description().objects[1].firstTriangle)) continue;
    ++links;
    EXPECT_TRUE(l.flags & kLinkSpecular);
  }
  EXPECT_GT(links, 0u);
}

TEST(Pass1Determinism, OneAndTwoThreadsGiveTheSameBits) {
  SceneDescription d = pass1test::cornellBox(true);
  Material mirror;
  mirror.kind = MaterialKind::Mirror;
  mirror.baseColor = Rgb(0.9f);
  const uint32_t m = addMaterial(d, mirror);
  addQuad(d, {0.1f, 0.1f, 0.55f}, {0.1f, 0.4f, 0.55f}, {0.45f, 0.4f, 0.55f}, {0.45f, 0.1f, 0.55f}, m, "mirror");
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 400'000;
  settings.particlesPerIteration = 50'000;
  const Pass1Solution one = pass1test::solveWithThreads(scene, settings, 1),
                      two = pass1test::solveWithThreads(scene, settings, 2);
  ASSERT_EQ(one.hierarchy.elements().size(), two.hierarchy.elements().size());
  ASSERT_EQ(one.links.size(), two.links.size());
  EXPECT_GT(one.statistics.iterations, 4u);
  EXPECT_EQ(0, std::memcmp(one.radiosity.data(), two.radiosity.data(), one.radiosity.size() * sizeof(Rgb)));
  EXPECT_EQ(0, std::memcmp(one.irradiance.data(), two.irradiance.data(), one.irradiance.size() * sizeof(Rgb)));
  for (size_t i = 0; i < one.links.size(); ++i) {
    const Link &a = one.links.all()[i], &b = two.links.all()[i];
    ASSERT_TRUE(a.receiver == b.receiver && a.source == b.source && a.hits == b.hits && a.flags == b.flags);
    ASSERT_EQ(0, std::memcmp(&a.power, &b.power, sizeof(Rgb)));
  }
}

}  // namespace
}  // namespace twopass
