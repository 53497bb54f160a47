// The radiosity image: the ambient term exact in the furnace, Gouraud against flat,
// determinism across thread counts.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "radiosity/radiosity_image.h"
#include "radiosity_test_scenes.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass {
namespace {

using namespace radiositytest;

RadiosityImageSettings smallImage() {
  RadiosityImageSettings settings;
  settings.width = 24;
  settings.height = 16;
  settings.samplesPerPixel = 2;
  return settings;
}

RenderedImage render(const RenderScene& scene, const RadiositySolution& s, const RadiosityImageSettings& settings) {
  return renderRadiosity(scene, s, scene.description().cameras.at(0), settings, CancelToken{}, {}).image;
}

TEST(RadiosityImage, BeforeAnyShotTheAmbientTermAloneShowsTheFurnaceExactly) {
  // Unshot = all emitted power (E = pi everywhere the air is), mean albedo 0.5: the ambient
  // irradiance pi / 0.5 is the converged one, so every pixel shows Le + 0.5 * 2 pi / pi = 2.
  const RenderScene scene(libraryScene("scenes/furnace/furnace-0.5.gltf"));
  RadiositySettings settings;
  settings.elementSize = 1.0f;
  const RadiositySolver solver(scene, settings);
  const RenderedImage image = render(scene, solver.solution(), smallImage());
  const std::vector<float>& px = image.layers[0].pixels;
  for (size_t i = 0; i < px.size(); i += 4)
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(px[i + size_t(c)], 2.0f, 2e-5f) << "pixel " << i / 4;
  RadiosityImageSettings off = smallImage();
  off.ambient = false;
  EXPECT_NEAR(render(scene, solver.solution(), off).layers[0].pixels[0], 1.0f, 1e-6f);  // emission alone
}

TEST(RadiosityImage, GouraudAndFlatAgreeOnTheMeanAndOneAndTwoThreadsAreBitIdentical) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  RadiositySettings settings;
  settings.elementSize = 0.1f;
  settings.maxShots = 30;
  const RadiositySolution s = solveRadiosity(scene, settings);
  RadiosityImageSettings imageSettings = smallImage();
  const auto renderWith = [&](int threads, bool smooth) {
    tbb::task_arena arena(threads);
    RadiosityImageSettings local = imageSettings;
    local.smooth = smooth;
    return arena.execute([&] { return render(scene, s, local); });
  };
  const RenderedImage one = renderWith(1, true), two = renderWith(2, true);
  EXPECT_EQ(one.layers[0].pixels, two.layers[0].pixels);
  const RenderedImage flat = renderWith(2, false);
  double smoothSum = 0, flatSum = 0;
  for (size_t i = 0; i < one.layers[0].pixels.size(); i += 4) {
    smoothSum += one.layers[0].pixels[i];
    flatSum += flat.layers[0].pixels[i];
  }
  EXPECT_GT(smoothSum, 0.0);
  EXPECT_NEAR(flatSum / smoothSum, 1.0, 0.1);
  EXPECT_NE(one.layers[0].pixels, flat.layers[0].pixels);
}

}  // namespace
}  // namespace twopass
