// The rough first-pass image: the furnace shows B / pi everywhere and the elements layer
// shows the refinement; through the one camera render loop it is the same for any thread
// count and split into passes, and it has cancellation, a time budget and progress.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <set>

#include "../pass1/pass1_test_scenes.h"
#include "../path_tracer/test_scenes.h"
#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"

namespace twopass {
namespace {

TEST(FirstPassImage, FurnaceShowsRadiosityOverPiEverywhere) {
  const RenderScene scene(test::furnaceBox(0.5f, kInvPi));
  Pass1Settings settings;
  settings.particles = 1'000'000;
  Pass1Solution s = solvePass1(scene, settings);
  const Camera camera = test::lookAt({0.5f, 0.5f, 0.9f}, {0, 0, -1}, {0, 1, 0}, 1.2f);
  for (bool smooth : {false, true}) {
    FirstPassImageSettings image;
    image.width = 48;
    image.height = 32;
    image.samplesPerPixel = 1;
    image.smooth = smooth;
    const RenderedImage result = renderFirstPassImage(scene, s, camera, image);
    const ImageLayer* beauty = result.findLayer("");
    ASSERT_NE(beauty, nullptr);
    double sum = 0;
    for (size_t i = 0; i < beauty->pixels.size(); i += 4) sum += beauty->pixels[i];
    // B = E / (1 - rho) = 2 W/m^2, seen as radiance 2 / pi (emission 1/pi plus rho H / pi).
    EXPECT_NEAR(sum / double(image.width * image.height), 2.0 / kPi, 0.02 * 2.0 / kPi) << "smooth " << smooth;
    const ImageLayer* elements = result.findLayer("elements");
    ASSERT_NE(elements, nullptr);
    std::set<float> colours;
    for (size_t i = 0; i < elements->pixels.size(); i += 3) colours.insert(elements->pixels[i]);
    EXPECT_GT(colours.size(), 10u);  // many leaves in view
  }
}


// The Cornell box with blocks and a 200k-particle pass 1.
struct CornellFirstPass {
  RenderScene scene{pass1test::cornellBox(true)};
  Pass1Solution solution = [this] {
    Pass1Settings settings;
    settings.particles = 200'000;
    return solvePass1(scene, settings);
  }();
  // The classic view from the open side (z < 0), looking in.
  Camera camera = test::lookAt({0.278f, 0.273f, -0.8f}, {0, 0, 1}, {0, 1, 0}, 0.686f);
};

FirstPassImageSettings smallImage(int spp) {
  FirstPassImageSettings image;
  image.width = 40;
  image.height = 30;
  image.samplesPerPixel = spp;
  return image;
}

TEST(FirstPassImage, IsTheSameForAnyThreadCount) {
  const CornellFirstPass box;
  const FirstPassImageSettings image = smallImage(6);
  RenderedImage one, two;
  {
    tbb::task_arena arena(1);
    arena.execute([&] { one = renderFirstPassImage(box.scene, box.solution, box.camera, image); });
  }
  {
    tbb::task_arena arena(2);
    arena.execute([&] { two = renderFirstPassImage(box.scene, box.solution, box.camera, image); });
  }
  ASSERT_EQ(one.layers.size(), two.layers.size());
  double sum = 0;
  for (size_t l = 0; l < one.layers.size(); ++l) {
    EXPECT_EQ(one.layers[l].name, two.layers[l].name);
    EXPECT_EQ(one.layers[l].pixels, two.layers[l].pixels) << "layer '" << one.layers[l].name << "'";
  }
  for (size_t i = 0; i < one.layers[0].pixels.size(); i += 4) sum += one.layers[0].pixels[i];
  EXPECT_GT(sum, 0.0);  // the view does see lit surfaces
}

TEST(FirstPassImage, ACancelledRenderSaysSoAndReturnsAnImage) {
  const CornellFirstPass box;
  CancelToken cancel;
  cancel.cancel();
  const CameraRenderResult result =
      renderFirstPass(box.scene, box.solution, box.camera, smallImage(16), cancel, {});
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(result.samplesPerPixel, 0);
  EXPECT_EQ(result.image.width, 40);
  ASSERT_NE(result.image.findLayer(""), nullptr);
}

TEST(FirstPassImage, ATimeBudgetAloneRendersWholePassesAndReportsProgress) {
  const CornellFirstPass box;
  FirstPassImageSettings image = smallImage(0);
  image.timeBudgetSeconds = 0.3;
  std::atomic<int> updates{0};
  std::atomic<bool> wrongStage{false};
  const CameraRenderResult result =
      renderFirstPass(box.scene, box.solution, box.camera, image, CancelToken{}, [&](const ProgressUpdate& u) {
        ++updates;
        if (u.stage != "firstpass" || !(u.fraction >= 0 && u.fraction <= 1)) wrongStage = true;
      });
  EXPECT_FALSE(result.interrupted);
  ASSERT_GE(result.samplesPerPixel, 2);  // (one sample per pixel would sample the pixel centre)
  EXPECT_GT(updates.load(), 0);
  EXPECT_GE(result.raysTraced, uint64_t(40 * 30) * uint64_t(result.samplesPerPixel));  // a camera ray each
  EXPECT_FALSE(wrongStage.load());
  // The passes were 1, 1, 2, 4, ...: a time-bounded image equals one of that sample count.
  const RenderedImage fixed = renderFirstPassImage(box.scene, box.solution, box.camera, smallImage(result.samplesPerPixel));
  EXPECT_EQ(result.image.findLayer("")->pixels, fixed.findLayer("")->pixels);
  bool spp = false;
  for (const auto& [key, value] : result.image.metadata) spp |= key == "spp" && value == std::to_string(result.samplesPerPixel);
  EXPECT_TRUE(spp);
}

}  // namespace
}  // namespace twopass
