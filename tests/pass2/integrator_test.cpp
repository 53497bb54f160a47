// Orchestration of pass 2: determinism across thread counts, layers, budgets, errors.
#include <gtest/gtest.h>

#include <atomic>

#include "core/error.h"
#include "pass2_test_util.h"

namespace twopass {
namespace {

using pass2test::kCornellCamera;

class Pass2Integrator : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new RenderScene(pass2test::cornellBoxWithMirrorBlock());
    solution_ = new Pass1Solution(pass2test::solve(*scene_, 200'000));
  }
  static void TearDownTestSuite() {
    delete solution_;
    delete scene_;
  }
  static RenderScene* scene_;
  static Pass1Solution* solution_;
};
RenderScene* Pass2Integrator::scene_ = nullptr;
Pass1Solution* Pass2Integrator::solution_ = nullptr;

TEST_F(Pass2Integrator, OneAndTwoThreadsGiveBitIdenticalImagesInBothModes) {
  for (GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
    // 40 x 24: not a multiple of the tile size, to cover partial tiles.
    const Pass2Settings s = pass2test::pass2Settings(mode, 40, 24, 4, 3);
    const Pass2RenderResult one = pass2test::renderPass2(*scene_, *solution_, kCornellCamera, s, 1);
    const Pass2RenderResult two = pass2test::renderPass2(*scene_, *solution_, kCornellCamera, s, 2);
    ASSERT_EQ(one.image.layers.size(), two.image.layers.size());
    for (size_t l = 0; l < one.image.layers.size(); ++l)
      EXPECT_EQ(one.image.layers[l].pixels, two.image.layers[l].pixels) << "layer '" << one.image.layers[l].name << "'";
    EXPECT_EQ(one.raysTraced, two.raysTraced);
  }
}

TEST_F(Pass2Integrator, LayersAreThereAndBeautyIsDirectPlusIndirect) {
  const Pass2RenderResult r = pass2test::renderPass2(*scene_, *solution_, kCornellCamera,
                                                     pass2test::pass2Settings(GatherMode::Final, 20, 20, 4));
  for (const char* name : {"", "direct", "indirect", "firstpass", "albedo", "N", "Z"})
    ASSERT_NE(r.image.findLayer(name), nullptr) << name;
  const ImageLayer& beauty = *r.image.findLayer("");
  const ImageLayer& direct = *r.image.findLayer("direct");
  const ImageLayer& indirect = *r.image.findLayer("indirect");
  for (size_t p = 0; p < 400; ++p)
    for (int c = 0; c < 3; ++c) {
      const float sum = direct.pixels[3 * p + c] + indirect.pixels[3 * p + c];
      EXPECT_NEAR(beauty.pixels[4 * p + c], sum, 1e-5f * (1.0f + sum));
    }
  // Every pixel sees the box: alpha 1, finite depth.
  for (size_t p = 0; p < 400; ++p) {
    EXPECT_EQ(beauty.pixels[4 * p + 3], 1.0f);
    EXPECT_TRUE(std::isfinite(r.image.findLayer("Z")->pixels[p]));
  }
  // The first pass layer shows the same room: its mean within 15% of the beauty's.
  EXPECT_NEAR(pass2test::layerMean(r.image, "firstpass"), pass2test::layerMean(r.image), 0.15 * pass2test::layerMean(r.image));
  EXPECT_GT(pass2test::layerMean(r.image, "indirect"), 0.05 * pass2test::layerMean(r.image));
}

// Every gather ray "short": final never reads the first pass and must be guided exactly
// (both draw the same numbers in the same order).
TEST_F(Pass2Integrator, FinalWithUnboundedShortRayFactorIsGuidedBitForBit) {
  Pass2Settings s = pass2test::pass2Settings(GatherMode::Final, 20, 16, 4, 9);
  s.shortRayFactor = 1e30f;
  const Pass2RenderResult final = pass2test::renderPass2(*scene_, *solution_, kCornellCamera, s);
  s.mode = GatherMode::Guided;
  const Pass2RenderResult guided = pass2test::renderPass2(*scene_, *solution_, kCornellCamera, s);
  EXPECT_EQ(final.image.findLayer("")->pixels, guided.image.findLayer("")->pixels);
  // And with the default factor final does stop early: fewer rays.
  s.mode = GatherMode::Final;
  s.shortRayFactor = Pass2Settings{}.shortRayFactor;
  const Pass2RenderResult normal = pass2test::renderPass2(*scene_, *solution_, kCornellCamera, s);
  EXPECT_LT(normal.raysTraced, guided.raysTraced * 3 / 4);
}

TEST_F(Pass2Integrator, InvalidSettingsAreInputErrors) {
  Pass2Settings s = pass2test::pass2Settings(GatherMode::Final, 8, 8, 1);
  auto render = [&] { renderFinalGather(*scene_, *solution_, kCornellCamera, s, CancelToken{}, nullptr); };
  s.alpha = 0.0f;  // no BSDF share: light the links miss would be lost
  EXPECT_THROW(render(), InputError);
  s.alpha = 0.5f;
  s.width = 0;
  EXPECT_THROW(render(), InputError);
  s.width = 8;
  s.samplesPerPixel = 0;
  EXPECT_THROW(render(), InputError);
  s.samplesPerPixel = 1;
  s.shortRayFactor = -1.0f;
  EXPECT_THROW(render(), InputError);
}

TEST_F(Pass2Integrator, CancellationReturnsAnInterruptedImage) {
  CancelToken cancel;
  cancel.cancel();
  const Pass2RenderResult r = renderFinalGather(*scene_, *solution_, kCornellCamera,
                                                pass2test::pass2Settings(GatherMode::Guided, 32, 32, 4), cancel, nullptr);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.samplesPerPixel, 0);
  EXPECT_EQ(r.image.findLayer("")->pixels[3], 0.0f);  // no samples: A = 0
}

TEST_F(Pass2Integrator, TimeBudgetGivesAtLeastOneSampleAndProgressReports) {
  Pass2Settings s = pass2test::pass2Settings(GatherMode::Final, 16, 16, 0);
  s.timeBudgetSeconds = 0.2;
  std::atomic<int> updates{0};
  const Pass2RenderResult r =
      renderFinalGather(*scene_, *solution_, kCornellCamera, s, CancelToken{}, [&](const ProgressUpdate& u) {
        EXPECT_EQ(u.stage, "pass2");
        updates.fetch_add(1);
      });
  EXPECT_GE(r.samplesPerPixel, 1);
  EXPECT_FALSE(r.interrupted);
  EXPECT_GT(updates.load(), 0);
  EXPECT_GT(r.raysTraced, 256u);
}

}  // namespace
}  // namespace twopass
