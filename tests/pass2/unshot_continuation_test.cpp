// An unfinished pass 1 (a short budget stops its incremental phase) lacks the light its
// unshot radiosity would still give. Final's reads of pass 1 make it up by tracing on from
// the point read (GatherTracer::unshotLight): in expectation final then shows what a finished
// pass 1 would, so a short budget costs noise, not light.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "pass1_solution/solution_file.h"
#include "pass2_test_util.h"

namespace twopass {
namespace {

const Camera kFurnaceCamera = test::lookAt({0.5f, 0.5f, 0.1f}, {0.2f, -0.1f, 1}, {0, 1, 0}, 1.2f);

// 3000 particles stop the furnace's incremental phase after a few steps (the plan needs ~31
// at rho 0.8), with a large share of the power unshot.
Pass1Solution unfinishedFurnaceSolution(const RenderScene& scene) {
  Pass1Solution solution = pass2test::solve(scene, 3'000);
  EXPECT_GT(solution.statistics.unshotFraction, 0.2) << "the test needs an unfinished pass 1";
  EXPECT_EQ(solution.unshotRadiosity.size(), solution.radiosity.size());
  return solution;
}

TEST(Pass2UnshotContinuation, FinalFromAnUnfinishedPass1SeesTheFurnacesExactRadiance) {
  const float rho = 0.8f;
  const RenderScene scene(test::furnaceBox(rho, 1.0f));
  Pass1Solution solution = unfinishedFurnaceSolution(scene);
  const double expected = 1.0 / (1.0 - rho);  // 5
  std::printf("pass 1: %u iterations, unshot %.1f%%, missing-light ratio %.3f\n", solution.statistics.iterations,
              100 * solution.statistics.unshotFraction, solution.missingLightRatio());
  const Pass2Settings settings = pass2test::pass2Settings(GatherMode::Final, 24, 16, 64);
  const double madeUp = pass2test::layerMean(pass2test::renderPass2(scene, solution, kFurnaceCamera, settings).image);
  // Without the continuation (the unshot radiosity dropped) the same solution is far dark:
  // this is what the test guards against.
  solution.unshotRadiosity.clear();
  const double lacking = pass2test::layerMean(pass2test::renderPass2(scene, solution, kFurnaceCamera, settings).image);
  std::printf("final: %.4f with the continuation, %.4f without, exact %.4f\n", madeUp, lacking, expected);
  // The mean's noise (continued paths through a coarse pass 1): 4.997 at this seed; 3% allowed.
  EXPECT_NEAR(madeUp, expected, 0.03 * expected);
  EXPECT_LT(lacking, 0.85 * expected);
}

TEST(Pass2UnshotContinuation, AFinishedPass1HasNoUnshotRadiosityAndNothingChanges) {
  const RenderScene scene(test::furnaceBox(0.5f, 1.0f));
  const Pass1Solution solution = pass2test::solve(scene, 200'000);
  EXPECT_TRUE(solution.unshotRadiosity.empty());
  EXPECT_EQ(solution.missingLightRatio(), 0.0);
}

TEST(Pass2UnshotContinuation, DeterministicAcrossThreadCountsAndKeptInTheSolutionFile) {
  const RenderScene scene(test::furnaceBox(0.8f, 1.0f));
  const Pass1Solution solution = unfinishedFurnaceSolution(scene);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("twopass-unshot-" + std::to_string(::getpid()) + ".tp1");
  saveSolution(solution, file);
  const Pass1Solution loaded = loadSolution(file, scene);
  std::filesystem::remove(file);
  ASSERT_EQ(loaded.unshotRadiosity.size(), solution.unshotRadiosity.size());
  for (size_t i = 0; i < solution.unshotRadiosity.size(); ++i)
    ASSERT_EQ(loaded.unshotRadiosity[i], solution.unshotRadiosity[i]) << "element " << i;
  EXPECT_EQ(hashSolution(loaded), hashSolution(solution));
  const Pass2Settings settings = pass2test::pass2Settings(GatherMode::Final, 16, 12, 8);
  const RenderedImage one = pass2test::renderPass2(scene, solution, kFurnaceCamera, settings, 1).image;
  const RenderedImage two = pass2test::renderPass2(scene, loaded, kFurnaceCamera, settings, 2).image;
  EXPECT_EQ(one.findLayer("")->pixels, two.findLayer("")->pixels);
}

}  // namespace
}  // namespace twopass
