// The learned BSDF share of the gather mixture (mixture_learning.h): the same shares for any
// thread count, and low where one sunlit patch lights a room.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <vector>

#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/mixture_learning.h"
#include "pass2_test_util.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass {
namespace {

RenderScene sunPatchRoom() {
  return RenderScene(loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "stress" / "sun-patch" /
                                   "sun-patch.gltf"));
}

std::vector<uint32_t> learnedLevels(const RenderScene& scene, const Pass1Solution& solution, int threads) {
  GatherMixture mixture(solution);
  tbb::task_arena arena(threads);
  arena.execute([&] { learnGatherShares(scene, mixture); });
  std::vector<uint32_t> levels;
  for (ElementId head : mixture.chainHeads().heads) levels.push_back(mixture.shareLevelOf(head));
  return levels;
}

TEST(MixtureLearning, SharesDoNotDependOnTheThreadCount) {
  const RenderScene scene = sunPatchRoom();
  const Pass1Solution solution = pass2test::solve(scene, 200'000);
  const std::vector<uint32_t> one = learnedLevels(scene, solution, 1), two = learnedLevels(scene, solution, 2);
  ASSERT_GT(one.size(), 20u);
  EXPECT_EQ(one, two);
}

// The sun patch: nearly all indirect light leaves one bright floor patch, which cosine
// sampling finds rarely from the walls and ceiling: most of the room (by area) leans on the
// links. Every share stays within [kMinShare, 1].
TEST(MixtureLearning, ASunlitPatchTakesLowSharesAroundIt) {
  const RenderScene scene = sunPatchRoom();
  const Pass1Solution solution = pass2test::solve(scene, 200'000);
  GatherMixture mixture(solution);
  learnGatherShares(scene, mixture);
  const GatherMixture::ChainHeads chains = mixture.chainHeads();
  double area = 0, lowArea = 0;
  for (size_t i = 0; i < chains.heads.size(); ++i) {
    const float share = MixtureLearning::shareOfLevel(mixture.shareLevelOf(chains.heads[i]));
    EXPECT_GE(share, MixtureLearning::kMinShare - 0.01f);
    EXPECT_LE(share, 1.0f);
    double headArea = 0;
    for (uint32_t k = chains.firstLeaf[i]; k < chains.firstLeaf[i + 1]; ++k)
      headArea += solution.hierarchy.elements()[chains.leaves[k]].area;
    area += headArea;
    if (share <= 0.6f) lowArea += headArea;
  }
  std::printf("area with share <= 0.6: %.1f of %.1f m^2\n", lowArea, area);
  EXPECT_GT(lowArea, 0.3 * area);  // 47% at 200k particles
}

}  // namespace
}  // namespace twopass
