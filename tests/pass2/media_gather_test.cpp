// Pass 2 through participating media (issue 24): gathering points on camera segments in a
// medium, pass 1's volume elements read along final's gather rays, guided's free flights.
// The volumetric furnace is uniform for both; in a fogged Cornell box (a closed medium around
// the room, which the camera enters through its open front) final's mean bias is small and
// guided agrees with the path tracer pixel by pixel; both are deterministic across threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "image/image_compare.h"
#include "pass2_test_util.h"

namespace twopass {
namespace {

using pass2test::kCornellCamera;

// A closed 2 m cube emitting 0.5 with albedo 0.5 (radiance 1 everywhere) full of fog of
// albedo 1: the scene's filling medium, or (`closed`) a medium box around the cube, so that
// every wall lies inside a closed medium.
RenderScene volumetricFurnace(bool closed) {
  SceneDescription d;
  addBox(d, {0, 0, 0}, {2, 2, 2}, addMaterial(d, pass1test::diffuse(Rgb(0.5f), Rgb(0.5f))), true, "cube");
  const HomogeneousMedium fog = test::homogeneous("fog", Rgb(0.0f), Rgb(1.0f));
  if (closed) {
    addBox(d, {-0.1f, -0.1f, -0.1f}, {2.1f, 2.1f, 2.1f}, test::addMediumMaterial(d, fog), false, "fog-box");
  } else {
    d.media.push_back(fog);
    d.sceneMedium = 0;
  }
  return RenderScene(std::move(d));
}

// The Cornell box inside a closed box of smoke (sigma_s 2, sigma_a 0.5 /m, g 0.3) a centimetre
// larger on every side: the room's surfaces lie in the smoke, the camera outside it.
RenderScene smokyCornellBox() {
  SceneDescription d = pass1test::cornellBox(true);
  addBox(d, {-0.01f, -0.01f, -0.01f}, {0.57f, 0.56f, 0.57f},
         test::addMediumMaterial(d, test::homogeneous("smoke", Rgb(0.5f), Rgb(2.0f), 0.3f)), false, "smoke");
  return RenderScene(std::move(d));
}

TEST(Pass2Media, TheVolumetricFurnaceIsUniformForFinalAndGuided) {
  const Camera camera = test::lookAt({0.3f, 0.4f, 0.5f}, {1, 0.8f, 0.9f}, {0, 1, 0}, 1.2f);
  for (const bool closed : {false, true}) {
    const RenderScene scene = volumetricFurnace(closed);
    const Pass1Solution solution = pass2test::solve(scene, 300'000);
    for (const GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
      const Pass2Settings settings = pass2test::pass2Settings(mode, 16, 16, 16);
      const RenderedImage image = pass2test::renderPass2(scene, solution, camera, settings).image;
      const ImageLayer* beauty = image.findLayer("");
      double sum = 0, worst = 0;
      for (size_t i = 0; i < beauty->pixels.size(); i += 4) {
        ASSERT_TRUE(std::isfinite(beauty->pixels[i]));
        sum += beauty->pixels[i];
        worst = std::max(worst, std::fabs(beauty->pixels[i] - 1.0));
      }
      const double mean = sum / (16.0 * 16.0);
      const char* name = mode == GatherMode::Final ? "final" : "guided";
      std::printf("%s, %s fog: mean %.4f, worst pixel off by %.3f\n", name, closed ? "closed" : "filling", mean, worst);
      // The fog alone would show 1 - T, the walls alone T (optical depth 2 to 3.5 across the view).
      EXPECT_NEAR(mean, 1.0, mode == GatherMode::Final ? 0.02 : 0.04) << name << (closed ? ", closed" : ", filling");
      EXPECT_LT(worst, mode == GatherMode::Final ? 0.25 : 1.5) << name;  // guided: 16 spp of noise
    }
  }
}

// Final against a 512-spp path reference: the mean within 3% (pass 1 re-emits the smoke's
// light isotropically, g = 0.3; bench/MEDIA.md measures the rest).
TEST(Pass2Media, FinalsMeanBiasInASmokyCornellBoxIsSmall) {
  const RenderScene scene = smokyCornellBox();
  const Pass1Solution solution = pass2test::solve(scene, 600'000);
  const PathRenderResult reference = pass2test::renderPath(scene, kCornellCamera, 24, 24, 512, 7);
  const Pass2RenderResult final =
      pass2test::renderPass2(scene, solution, kCornellCamera, pass2test::pass2Settings(GatherMode::Final, 24, 24, 32));
  const ImageComparison c = compareImages(final.image, reference.image);
  std::printf("final against path in smoke: mean relative bias %+.4f, relative MSE %.5f\n", c.meanRelativeBias,
              c.relativeMse);
  EXPECT_LT(std::fabs(c.meanRelativeBias), 0.03) << comparisonToText(c);
}

// Guided is unbiased: a per-pixel Welch z-test of the means of 8 seeds against the path tracer's
// (about 14 degrees of freedom: an unbiased pixel exceeds |z| 3.5 with probability ~0.3%), with
// directions at collisions by the phase function alone (the default) and by the link mixture
// at phase share 0.5 (volume_mixture.h).
TEST(Pass2Media, GuidedAgreesWithThePathTracerPerPixelInSmoke) {
  const RenderScene scene = smokyCornellBox();
  const Pass1Solution solution = pass2test::solve(scene, 200'000);
  constexpr int kSeeds = 8, kSize = 16;
  std::vector<RenderedImage> path;
  for (int k = 0; k < kSeeds; ++k)
    path.push_back(pass2test::renderPath(scene, kCornellCamera, kSize, kSize, 32, 200 + uint64_t(k)).image);
  const pass2test::PixelStatistics p = pass2test::statistics(path);
  for (const float phaseShare : {1.0f, 0.5f}) {
    std::vector<RenderedImage> guided;
    for (int k = 0; k < kSeeds; ++k) {
      Pass2Settings s = pass2test::pass2Settings(GatherMode::Guided, kSize, kSize, 16, 100 + uint64_t(k));
      s.mediumPhaseShare = phaseShare;
      guided.push_back(pass2test::renderPass2(scene, solution, kCornellCamera, s).image);
    }
    const pass2test::PixelStatistics g = pass2test::statistics(guided);
    size_t failing = 0;
    for (size_t v = 0; v < g.mean.size(); ++v) {
      const double variance = g.varianceOfMean[v] + p.varianceOfMean[v];
      failing += variance == 0 ? g.mean[v] != p.mean[v] : std::fabs(g.mean[v] - p.mean[v]) / std::sqrt(variance) > 3.5;
    }
    const pass2test::MeanComparison global = pass2test::compareImageMeans(p.imageMeans, g.imageMeans);
    std::printf("guided (phase share %.1f) vs path in smoke: %zu of %zu pixel channels beyond |z| 3.5, global z %.2f "
                "(%.5f, %.5f)\n",
                phaseShare, failing, g.mean.size(), global.z, global.b, global.a);
    EXPECT_LE(double(failing), 0.01 * double(g.mean.size())) << "phase share " << phaseShare;
    EXPECT_LT(std::fabs(global.z), 4.0) << "phase share " << phaseShare;
  }
}

TEST(Pass2Media, RendersAreIdenticalOnOneAndTwoThreads) {
  const RenderScene scene = smokyCornellBox();
  const Pass1Solution solution = pass2test::solve(scene, 50'000);
  for (const GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
    const Pass2Settings settings = pass2test::pass2Settings(mode, 16, 16, 4);
    const RenderedImage one = pass2test::renderPass2(scene, solution, kCornellCamera, settings, 1).image;
    const RenderedImage two = pass2test::renderPass2(scene, solution, kCornellCamera, settings, 2).image;
    EXPECT_EQ(one.findLayer("")->pixels, two.findLayer("")->pixels);
  }
}

}  // namespace
}  // namespace twopass
