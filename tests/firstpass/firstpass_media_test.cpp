// The first-pass image through media (issue 24): in the volumetric furnace every pixel is the
// furnace's radiance, whatever the fog in front of the walls (their light attenuated, the
// fog's own in-scattered light making up for it exactly); an absorbing slab darkens what is
// behind it by Beer-Lambert.
#include <gtest/gtest.h>

#include <cmath>

#include "../pass1/pass1_test_scenes.h"
#include "../path_tracer/test_scenes.h"
#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"

namespace twopass {
namespace {

TEST(FirstPassMedia, TheVolumetricFurnaceLooksUniform) {
  SceneDescription d;
  addBox(d, {0, 0, 0}, {2, 2, 2}, addMaterial(d, pass1test::diffuse(Rgb(0.5f), Rgb(0.5f))), true, "cube");
  d.media.push_back(test::homogeneous("fog", Rgb(0.0f), Rgb(1.0f)));
  d.sceneMedium = 0;
  const RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 600'000;
  const Pass1Solution s = solvePass1(scene, settings);
  FirstPassImageSettings image;
  image.width = image.height = 16;
  image.samplesPerPixel = 1;
  const RenderedImage result =
      renderFirstPassImage(scene, s, test::lookAt({0.3f, 0.4f, 0.5f}, {1, 0.8f, 0.9f}, {0, 1, 0}, 1.2f), image);
  const ImageLayer* beauty = result.findLayer("");
  double sum = 0, worst = 0;
  for (size_t i = 0; i < beauty->pixels.size(); i += 4) {
    sum += beauty->pixels[i];
    worst = std::max(worst, std::fabs(beauty->pixels[i] - 1.0));
  }
  const double mean = sum / (image.width * image.height);
  // The fog alone (optical depth 2 to 3.5 across the view) would show 1 - T; the walls alone T.
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_LT(worst, 0.08);
}

TEST(FirstPassMedia, AnAbsorbingSlabDarkensWhatIsBehindIt) {
  SceneDescription d;
  const uint32_t emitter = addMaterial(d, pass1test::diffuse(Rgb(0.0f), Rgb(1.0f)));
  addQuad(d, {-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}, emitter, "emitter");
  const Rgb sigmaA{0.5f, 1.0f, 2.0f};
  addBox(d, {-10, -10, 1}, {10, 10, 2}, test::addMediumMaterial(d, test::homogeneous("ink", sigmaA, Rgb(0.0f))), false,
         "slab");
  const RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 20'000;
  const Pass1Solution s = solvePass1(scene, settings);
  FirstPassImageSettings image;
  image.width = image.height = 1;
  image.samplesPerPixel = 1;
  const RenderedImage result = renderFirstPassImage(scene, s, test::lookAt({0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 0.01f), image);
  const ImageLayer* beauty = result.findLayer("");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(beauty->pixels[size_t(c)], std::exp(-sigmaA[c]), 1e-4f) << c;
}

}  // namespace
}  // namespace twopass
