// Caustic stand-ins (Pass2Settings::causticStandIn, pass1_solution/specular_chain.h): emitted light
// along mirror and glass chains that next-event estimation cannot sample well comes, at
// final's first gathering points where it is a minor part of the light, from pass 1's
// kLinkCaustic links instead of from gather rays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "pass1_solution/link_store.h"
#include "pass2_test_util.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass {
namespace {

// The Cornell box (with its blocks) whose floor, ceiling and back wall are mirrors
// (reflectance 0.9): light that reflects in two of them on its way to the side walls and the
// blocks is a chain of planar mirrors that the mirror light cannot sample (one mirror it can).
SceneDescription cornellBoxWithThreeMirrors() {
  SceneDescription d = pass1test::cornellBox(true);
  const uint32_t id = addMaterial(d, pass2test::specularMaterial("mirror", MaterialKind::Mirror, Rgb(0.9f)));
  for (const SceneObject& o : d.objects)
    if (o.name == "floor" || o.name == "back" || o.name.rfind("ceiling", 0) == 0)
      for (uint32_t t = o.firstTriangle; t < o.firstTriangle + o.triangleCount; ++t) d.geometry.materialIds[t] = id;
  return d;
}

double causticLinkPower(const Pass1Solution& solution) {
  double sum = 0;
  for (const Link& l : solution.links.all())
    if (l.flags & kLinkCaustic) sum += sumComponents(l.power);
  return sum;
}

TEST(Pass1CausticLinks, OnlyChainsThatLightSamplingCannotReachAreFlagged) {
  // The mirror room: all light comes through one planar mirror, which the mirror light samples.
  const RenderScene room(
      loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "stress" / "mirror-room" / "mirror-room.gltf"));
  const Pass1Solution roomSolution = pass2test::solve(room, 100'000);
  double specular = 0;
  for (const Link& l : roomSolution.links.all())
    if (l.flags & kLinkSpecular) specular += sumComponents(l.power);
  EXPECT_GT(specular, 0.0);
  EXPECT_EQ(causticLinkPower(roomSolution), 0.0);

  const RenderScene box(cornellBoxWithThreeMirrors());
  const Pass1Solution boxSolution = pass2test::solve(box, 100'000);
  double total = 0;
  for (const Link& l : boxSolution.links.all()) {
    total += sumComponents(l.power);
    if (l.flags & kLinkCaustic) {
      EXPECT_TRUE(l.flags & kLinkSpecular);
    }
  }
  const double caustic = causticLinkPower(boxSolution);
  std::printf("three mirrors: caustic links carry %.2f%% of the links' power\n", 100.0 * caustic / total);
  EXPECT_GT(caustic, 0.02 * total);  // measured 5.8%
}

// Final renders of 24 x 24 at 64 spp over six seeds: each image's mean, and the direct layer's
// variance across the seeds summed over pixel channels (where the stood-in light lands).
struct FinalRuns {
  std::vector<double> means;
  double directVariance = 0;
};
FinalRuns renderFinalSeeds(const RenderScene& scene, const Pass1Solution& solution, bool standIn,
                           float maxShare = Pass2Settings{}.causticStandInMaxShare) {
  constexpr int kSeeds = 6;
  FinalRuns runs;
  std::vector<std::vector<float>> direct;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Pass2Settings s = pass2test::pass2Settings(GatherMode::Final, 24, 24, 64, uint64_t(seed));
    s.causticStandIn = standIn;
    s.causticStandInMaxShare = maxShare;
    const RenderedImage image = pass2test::renderPass2(scene, solution, pass2test::kCornellCamera, s).image;
    runs.means.push_back(pass2test::layerMean(image));
    direct.push_back(image.findLayer("direct")->pixels);
  }
  for (size_t i = 0; i < direct[0].size(); ++i) {
    double m = 0, m2 = 0;
    for (const auto& d : direct) m += d[i] / kSeeds, m2 += double(d[i]) * d[i] / kSeeds;
    runs.directVariance += (m2 - m * m) * kSeeds / (kSeeds - 1);
  }
  return runs;
}

// The path tracer's image mean: 4 seeds of 24 x 24 at 1024 spp.
double pathMean(const RenderScene& scene) {
  double path = 0;
  for (int seed = 1; seed <= 4; ++seed)
    path += pass2test::layerMean(pass2test::renderPath(scene, pass2test::kCornellCamera, 24, 24, 1024, uint64_t(seed)).image) / 4;
  return path;
}

// The stand-in keeps final's image mean (against final without it and the path tracer) and
// returns its direct layer's variance over that without it.
double expectMeanKept(const char* what, const FinalRuns& off, const FinalRuns& on, double path) {
  const pass2test::MeanComparison c = pass2test::compareImageMeans(off.means, on.means);
  const double ratio = on.directVariance / off.directVariance;
  std::printf("%s: means off %.5f, on %.5f (z %.2f), path %.5f; direct-layer variance on / off %.3f\n", what, c.a, c.b,
              c.z, path, ratio);
  EXPECT_LT(std::fabs(c.z), 4.0) << what;
  EXPECT_NEAR(c.b, path, 0.015 * path) << what;
  return ratio;
}

// Counted once: with the stand-in on, final's image mean is that of final without it and of
// the path tracer, while the noise of its direct layer (where that light lands) goes down.
// Measured (6 seeds of 24 x 24 at 64 spp, 400,000 particles; the path tracer 4 seeds at 1024
// spp): means off / on / path 0.10313 / 0.10338 (z 0.78) / 0.10350; direct-layer variance
// on / off 0.70.
TEST(Pass2CausticStandIn, CountsTheLightOnceAndWithLessNoise) {
  const RenderScene scene(cornellBoxWithThreeMirrors());
  const Pass1Solution solution = pass2test::solve(scene, 400'000);
  const FinalRuns off = renderFinalSeeds(scene, solution, false);
  EXPECT_LT(expectMeanKept("three mirrors", off, renderFinalSeeds(scene, solution, true), pathMean(scene)), 0.85);
}

// The Cornell box (no blocks) with a faceted glass ball on the floor, off the lamp's axis:
// light through it is bent (curved glass), which the glass light follows but rarely lands on
// the lamp with: the sparkles of the kitchen's table around its glasses.
SceneDescription cornellBoxWithGlassBall() {
  SceneDescription d = pass1test::cornellBox(false);
  test::addIcosphere(d, {0.2f, 0.1f, 0.25f}, 0.1f, 3,
                     addMaterial(d, pass2test::specularMaterial("glass", MaterialKind::Dielectric, Rgb(1.0f))));
  return d;
}

// As above, for light bent by glass. Where the ball's light is more than
// Pass2Settings::causticStandInMaxShare of what a point gets (its shadow, the focused spot) the
// gather keeps it, since element resolution would blur it; elsewhere the links stand in. The
// mean must stay, and the noise falls: a little at the default share, much more where the
// links stand in everywhere (any share: pass 1's irradiance is no longer a sum that holds the
// caustic links' uniform spread, so where it resolves the ball's shadow below that spread, share
// 1 kept the gather: variance 0.898). Measured (6 seeds of 24 x 24 at 64 spp, 400,000
// particles): means off / default / everywhere / path 0.12619 / 0.12613 / 0.12610 / 0.12683;
// direct-layer variance against off 0.908 and 0.462.
TEST(Pass2CausticStandIn, CountsLightBentByGlassOnce) {
  const RenderScene scene(cornellBoxWithGlassBall());
  const Pass1Solution solution = pass2test::solve(scene, 400'000);
  double caustic = 0, total = 0;
  for (const Link& l : solution.links.all()) {
    total += sumComponents(l.power);
    if (l.flags & kLinkCaustic) caustic += sumComponents(l.power);
  }
  std::printf("glass ball: caustic links carry %.2f%% of the links' power\n", 100.0 * caustic / total);
  EXPECT_GT(caustic, 0.01 * total);  // measured 3.2%
  const FinalRuns off = renderFinalSeeds(scene, solution, false);
  const double path = pathMean(scene);
  EXPECT_LT(expectMeanKept("default share", off, renderFinalSeeds(scene, solution, true), path), 0.95);
  EXPECT_LT(expectMeanKept("everywhere", off, renderFinalSeeds(scene, solution, true, 1e30f), path), 0.6);
}

}  // namespace
}  // namespace twopass
