// Pass 2 against the reference path tracer: guided is unbiased (per-pixel z-test of the
// means over independent seeds, plus a global mean test), final's mean bias is small.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "image/image_compare.h"
#include "pass2_test_util.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass {
namespace {

using pass2test::kCornellCamera;

constexpr int kWidth = 32, kHeight = 32;
constexpr int kSeeds = 16;  // independent images per method: per-pixel variances from their spread

struct Agreement {
  double failingShare = 0;  // share of pixel channels with |z| > 3.3
  double globalZ = 0;       // z of the difference of the image means
  double guidedMean = 0, pathMean = 0;
};

// Welch z per pixel channel between guided and path images of `scene`, K seeds each.
Agreement compareGuidedWithPath(const RenderScene& scene, int guidedSpp, int pathSpp,
                                const Camera& camera = kCornellCamera,
                                bool adaptiveShare = Pass2Settings{}.adaptiveShare) {
  const Pass1Solution solution = pass2test::solve(scene, 300'000);
  std::vector<RenderedImage> guided, path;
  for (int k = 0; k < kSeeds; ++k) {
    Pass2Settings s = pass2test::pass2Settings(GatherMode::Guided, kWidth, kHeight, guidedSpp, 100 + uint64_t(k));
    s.adaptiveShare = adaptiveShare;
    guided.push_back(pass2test::renderPass2(scene, solution, camera, s).image);
    path.push_back(pass2test::renderPath(scene, camera, kWidth, kHeight, pathSpp, 200 + uint64_t(k)).image);
  }
  const pass2test::PixelStatistics g = pass2test::statistics(guided), p = pass2test::statistics(path);
  Agreement a;
  size_t failing = 0, tested = 0;
  for (size_t v = 0; v < g.mean.size(); ++v) {
    const double variance = g.varianceOfMean[v] + p.varianceOfMean[v];
    if (variance == 0) {  // both exactly constant (background): must agree exactly
      failing += g.mean[v] != p.mean[v];
      ++tested;
      continue;
    }
    failing += std::fabs(g.mean[v] - p.mean[v]) / std::sqrt(variance) > 3.3;
    ++tested;
  }
  a.failingShare = double(failing) / double(tested);
  auto meanAndVariance = [](const std::vector<double>& x, double* mean, double* varianceOfMean) {
    *mean = 0;
    for (double v : x) *mean += v / double(x.size());
    *varianceOfMean = 0;
    for (double v : x) *varianceOfMean += (v - *mean) * (v - *mean) / double(x.size() - 1) / double(x.size());
  };
  double gv, pv;
  meanAndVariance(g.imageMeans, &a.guidedMean, &gv);
  meanAndVariance(p.imageMeans, &a.pathMean, &pv);
  a.globalZ = (a.guidedMean - a.pathMean) / std::sqrt(gv + pv);
  std::printf("guided vs path: %.2f%% of pixel channels beyond |z| 3.3, global z %.2f (means %.5f, %.5f)\n",
              100.0 * a.failingShare, a.globalZ, a.guidedMean, a.pathMean);
  return a;
}

// With 16 seeds per side the Welch statistic has about 30 degrees of freedom: a pixel of
// an unbiased pair exceeds |z| = 3.3 with probability ~0.25%. Fireflies make the spread of
// a few pixels' means unrepresentative, so 1% of the 3072 pixel channels may fail. The
// global test sees a bias of the whole image: accepting link samples whose point is hidden
// (a 2% excess on the box, 7.5% with the mirror) gives global z of about 10 and 1-2.5% of
// pixels failing.
TEST(Pass2Guided, AgreesWithThePathTracerPerPixelOnTheCornellBox) {
  const RenderScene scene(pass1test::cornellBox(true));
  const Agreement a = compareGuidedWithPath(scene, 32, 32);
  EXPECT_LT(a.failingShare, 0.01);
  EXPECT_LT(std::fabs(a.globalZ), 4.0) << "guided " << a.guidedMean << ", path " << a.pathMean;
}

TEST(Pass2Guided, AgreesWithThePathTracerPerPixelWithAMirror) {
  const RenderScene scene(pass2test::cornellBoxWithMirrorBlock());
  // The path tracer needs 1024 spp here: light through the block's faces reaches the ceiling
  // only when a BSDF sample reflects into the lamp, rare enough that at 32 spp x 16 seeds its
  // pixel means and their spread are both too low (guided with the mirror light then "failed"
  // 5.3% of channels, 2.5% against 128 spp, 0.55% against 512). With alpha 0.7 guided failed
  // 1.27% against 512 (0.94% with other seeds), 0.85% (0.62%) against 1024 and 0.72% against
  // 2048; at 96 spp, with less noise of its own, 3.7% against 512 and 1.0% against 2048. The
  // failing pixels are guided above path but for a few bright ones, and path's image mean
  // rises with its samples (0.11354 at 512, 0.11361 at 2048): path's missing tail, not a bias.
  const Agreement a = compareGuidedWithPath(scene, 32, 1024);
  EXPECT_LT(a.failingShare, 0.01);
  EXPECT_LT(std::fabs(a.globalZ), 4.0) << "guided " << a.guidedMean << ", path " << a.pathMean;
}

// The lamp behind a glass block: next-event estimation through glass (glass_light.h) and the
// gather share the paths diffuse point -> block -> lamp by MIS. The path tracer finds that
// light only when a BSDF sample refracts into the lamp, hence its 1024 spp. Guided gets 128:
// light through the block's fringe, where it shifts the lamp's image beyond where light
// samples aim, is the gather's alone, and at 32 spp those rare hits left guided's mean 1.3%
// low (1.3% of channels failing, global z -2.0); over 64 seeds at 32 spp its mean is path's.
// Without the gather's MIS weight (both counting that light in full) guided is 49% too bright
// (global z 98; 23% of channels fail).
TEST(Pass2Guided, AgreesWithThePathTracerPerPixelUnderAGlassCover) {
  const RenderScene scene(pass2test::cornellBoxWithGlassCover());
  const Agreement a = compareGuidedWithPath(scene, 128, 1024);
  EXPECT_LT(a.failingShare, 0.01);
  EXPECT_LT(std::fabs(a.globalZ), 4.0) << "guided " << a.guidedMean << ", path " << a.pathMean;
}

// The office of scenes/: blinds, desks, monitors and the glass partition put thin objects
// and contact everywhere. A link sample whose ray first hits another surface within the
// hit-distance tolerance (0.1% of the distance: the other face of a thin slat) must not
// count: that once gave guided +2% here (global z 5.9 in this test), when any leaf of the source cluster
// was accepted instead of the very leaf sampled. The path tracer takes 128 spp here: at 32
// its own heavy tails (light behind the blinds, found by cosine sampling only) made 1.46% of
// the pixel channels fail against guided with cosine sampling only (share 1 everywhere), 1.04%
// at 64, while the global z stayed near -1.2 (bench/SPEED_ACCURACY.md, second attempt).
TEST(Pass2Guided, AgreesWithThePathTracerInTheOffice) {
  SceneDescription d = loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "office" / "office.gltf");
  const Camera camera = selectCamera(d, "");
  const RenderScene scene(std::move(d));
  const Agreement a = compareGuidedWithPath(scene, 32, 128, camera);
  EXPECT_LT(a.failingShare, 0.01);
  EXPECT_LT(std::fabs(a.globalZ), 4.0) << "guided " << a.guidedMean << ", path " << a.pathMean;
}

// The sun-patch room of scenes/stress: one sunlit floor patch lights the rest, so most
// gathering points take a low learned BSDF share (mixture_learning.h); the image stays the
// path tracer's.
TEST(Pass2Guided, AgreesWithThePathTracerInTheSunPatchRoom) {
  SceneDescription d = loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "stress" / "sun-patch" /
                                     "sun-patch.gltf");
  const Camera camera = selectCamera(d, "room");
  const RenderScene scene(std::move(d));
  const Agreement a = compareGuidedWithPath(scene, 32, 64, camera);
  EXPECT_LT(a.failingShare, 0.01);
  EXPECT_LT(std::fabs(a.globalZ), 4.0) << "guided " << a.guidedMean << ", path " << a.pathMean;
}

// Final reads element averages: slightly biased. The reference's own noise on the mean at
// 512 spp over 1024 pixels is ~0.1%, well inside the 2% allowed.
TEST(Pass2Final, MeanBiasOnTheCornellBoxIsUnderTwoPercent) {
  const RenderScene scene(pass1test::cornellBox(true));
  const Pass1Solution solution = pass2test::solve(scene, 1'000'000);
  const PathRenderResult reference = pass2test::renderPath(scene, kCornellCamera, 32, 32, 512, 7);
  // Gather rays reading smooth (the default) and flat element values.
  for (const bool smooth : {true, false}) {
    Pass2Settings settings = pass2test::pass2Settings(GatherMode::Final, 32, 32, 32);
    settings.smoothGather = smooth;
    const Pass2RenderResult final = pass2test::renderPass2(scene, solution, kCornellCamera, settings);
    const ImageComparison c = compareImages(final.image, reference.image);
    std::printf("final (%s) against path: mean relative bias %+.4f, relative MSE %.5f\n", smooth ? "smooth" : "flat",
                c.meanRelativeBias, c.relativeMse);
    EXPECT_LT(std::fabs(c.meanRelativeBias), 0.02) << comparisonToText(c);
  }
}

}  // namespace
}  // namespace twopass
