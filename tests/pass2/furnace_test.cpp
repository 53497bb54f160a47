// No double counting: in a closed furnace (every surface emits radiance E and reflects
// with albedo rho) every pixel sees E / (1 - rho), in both modes.
#include <gtest/gtest.h>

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

INSTANTIATE_TEST_SUITE_P(Albedos, Pass2Furnace, ::testing::Values(0.5f, 0.8f));

}  // namespace
}  // namespace twopass
