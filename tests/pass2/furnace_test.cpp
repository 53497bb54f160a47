// No double counting: in a closed furnace (every surface emits radiance E and reflects
// with albedo rho) every pixel sees E / (1 - rho), in both modes.
#include <gtest/gtest.h>

#include <cstdio>

#include "pass2_gather/gather_mixture.h"
#include "pass2_test_util.h"

namespace twopass {
namespace {

class Pass2Furnace : public ::testing::TestWithParam<float> {};

TEST_P(Pass2Furnace, EveryPixelSeesEmissionOverOneMinusAlbedo) {
  const float rho = GetParam();
  const RenderScene scene(test::furnaceBox(rho, 1.0f));
  const Pass1Solution solution = pass2test::solve(scene, 400'000);
  const Camera camera = test::lookAt({0.5f, 0.5f, 0.1f}, {0.2f, -0.1f, 1}, {0, 1, 0}, 1.2f);
  const double expected = 1.0 / (1.0 - rho);
  for (GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
    const Pass2RenderResult r =
        pass2test::renderPass2(scene, solution, camera, pass2test::pass2Settings(mode, 24, 16, mode == GatherMode::Final ? 16 : 64));
    const double mean = pass2test::layerMean(r.image);
    // Guided: noise only (measured spread of the mean over seeds ~0.4% at 64 spp); final: plus pass 1's element error,
    // which enters only through the rho^2 / (1 - rho) share read from the elements.
    EXPECT_NEAR(mean, expected, 0.015 * expected) << (mode == GatherMode::Final ? "final" : "guided");
    // Direct is E + rho E (the emitter seen and its light reflected once), the rest indirect.
    EXPECT_NEAR(pass2test::layerMean(r.image, "direct"), 1.0 + rho, 0.015 * (1.0 + rho));
    // The first-pass layer is B / pi of the elements seen: E / (1 - rho) up to pass 1's error.
    EXPECT_NEAR(pass2test::layerMean(r.image, "firstpass"), expected, 0.02 * expected);
  }
}

// Links standing in for their sources' light (final mode) count that light once: gather
// rays that hit a standing-in source get zero weight. With the largest threshold 78% of the
// irradiance of every leaf stands in. The links inside a standing-in region are exact (the
// links of a leaf's chain sum to its irradiance, to rounding); a coarser link whose source
// contains the region gives it the region's share of its reflected power, which ignores how
// much of that coarse source the point sees: measured +2.65% here (5.132 for 5), hence 4%.
// (The option does not pay on the kitchen either: bench/SPEED_ACCURACY.md,
// "Pass2Settings::linkStandInSolidAngle"; it is off by default.)
TEST(Pass2FurnaceStandIn, LinksStandingInCountTheirLightOnce) {
  const float rho = 0.8f;
  const RenderScene scene(test::furnaceBox(rho, 1.0f));
  const Pass1Solution solution = pass2test::solve(scene, 400'000);
  const GatherMixture mixture(solution);
  const float everything = 4.0f * kPi;
  int leavesWithStandIns = 0, leaves = 0;
  double standInShare = 0;
  for (uint32_t e = 0; e < solution.hierarchy.elements().size(); ++e) {
    const SurfaceElement& element = solution.hierarchy.elements()[e];
    if (!element.isLeaf()) continue;
    const ElementId leaf = ElementId::make(ElementKind::Surface, e);
    GatherSources sources;
    mixture.sourcesAt(leaf, sources);
    LinkStandIns standIns;
    mixture.standInsAt(sources, solution.hierarchy.elementCentroid(e), solution.hierarchy.elementNormal(e), everything,
                       standIns);
    ++leaves;
    if (standIns.count > 0) {
      ++leavesWithStandIns;
      standInShare += luminance(standIns.irradiance) / luminance(solution.irradianceOf(leaf));
    }
  }
  ASSERT_GT(leavesWithStandIns, leaves / 10) << "stand-ins must occur for the test to mean anything";
  std::printf("%d of %d leaves have stand-ins, mean share of their irradiance %.3f\n", leavesWithStandIns, leaves,
              standInShare / leavesWithStandIns);
  const Camera camera = test::lookAt({0.5f, 0.5f, 0.1f}, {0.2f, -0.1f, 1}, {0, 1, 0}, 1.2f);
  Pass2Settings settings = pass2test::pass2Settings(GatherMode::Final, 24, 16, 16);
  settings.linkStandInSolidAngle = everything;
  const Pass2RenderResult r = pass2test::renderPass2(scene, solution, camera, settings);
  const double expected = 1.0 / (1.0 - rho);
  EXPECT_NEAR(pass2test::layerMean(r.image), expected, 0.04 * expected);
  // Direct light is not touched by stand-ins.
  EXPECT_NEAR(pass2test::layerMean(r.image, "direct"), 1.0 + rho, 0.015 * (1.0 + rho));
}

// Pass 1 as the roulette's control variate (Pass2Settings::rouletteControlVariate) keeps
// guided unbiased whatever pass 1 says: with every element's reflected radiosity tripled, the
// control is three times too large (and the roulette's adjoint wrong); the mean must not move.
TEST(Pass2FurnaceRouletteControl, GuidedStaysUnbiasedWhenPassOneIsWrong) {
  const float rho = 0.8f;
  const RenderScene scene(test::furnaceBox(rho, 1.0f));
  Pass1Solution solution = pass2test::solve(scene, 100'000);
  for (uint32_t e = 0; e < solution.radiosity.size(); ++e) {
    const ElementId id = ElementId::make(ElementKind::Surface, e);
    solution.radiosity[e] = solution.emittedRadiosityOf(id) + solution.reflectedRadiosityOf(id) * 3.0f;
  }
  const Camera camera = test::lookAt({0.5f, 0.5f, 0.1f}, {0.2f, -0.1f, 1}, {0, 1, 0}, 1.2f);
  const double expected = 1.0 / (1.0 - rho);
  double means[2];
  for (int on = 0; on < 2; ++on) {
    Pass2Settings settings = pass2test::pass2Settings(GatherMode::Guided, 24, 16, 192);
    settings.rouletteControlVariate = on != 0;
    means[on] = pass2test::layerMean(pass2test::renderPass2(scene, solution, camera, settings).image);
    // Noise only: the spread of the mean over render and pass-1 seeds (with the control
    // variate) is 0.3% at 192 spp; at 64 spp it was 0.7%, not the 0.4% once written here, and
    // the tolerance below only 2 sigma (a pass 1 planned differently, issue 22, drew -1.6%).
    EXPECT_NEAR(means[on], expected, 0.015 * expected) << (on ? "with" : "without") << " the control variate";
  }
  std::printf("guided with a 3x pass 1: %.4f without, %.4f with the control variate (expected %.4f)\n", means[0],
              means[1], expected);
  EXPECT_NE(means[0], means[1]) << "the control variate must change the estimate";
}

INSTANTIATE_TEST_SUITE_P(Albedos, Pass2Furnace, ::testing::Values(0.5f, 0.8f));

}  // namespace
}  // namespace twopass
