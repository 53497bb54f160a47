// The progressive preview: the iteration observer sees every iteration with a consistent
// solution, and the first-pass image carries the path tracer's extra layers.
#include <gtest/gtest.h>

#include <cmath>

#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"

namespace twopass {
namespace {

SceneDescription furnace(Rgb albedo) {
  SceneDescription d;
  addMaterial(d, pass1test::diffuse(albedo, Rgb(kInvPi)));
  addBox(d, {0, 0, 0}, {1, 1, 1}, 0, true, "room");
  return d;
}

// Area-weighted mean radiosity over the patch roots (sum of RGB / 3).
double meanRadiosity(const Pass1Solution& s) {
  double sum = 0, area = 0;
  for (uint32_t p = 0; p < s.hierarchy.patches().size(); ++p) {
    sum += double(s.hierarchy.patches()[p].area) * sumComponents(s.radiosity[p]) / 3.0;
    area += s.hierarchy.patches()[p].area;
  }
  return sum / area;
}

Camera insideTheFurnace() {
  Camera camera;
  camera.position = {0.5f, 0.5f, 0.9f};
  camera.forward = {0, 0, -1};
  camera.up = {0, 1, 0};
  camera.yfov = 1.2f;
  return camera;
}

TEST(Pass1Progressive, ObserverSeesEveryIterationWithAConsistentSolution) {
  RenderScene scene(furnace(Rgb(0.5f)));
  Pass1Settings settings;
  settings.particles = 800'000;
  settings.particlesPerIteration = 50'000;
  std::vector<uint32_t> seen;
  std::vector<double> means, pullErrors;
  std::vector<uint32_t> incremental;
  double previewMean = 0;
  const Pass1Solution final = solvePass1(scene, settings, {}, nullptr, [&](const Pass1Solution& s, uint32_t iteration) {
    seen.push_back(iteration);
    EXPECT_EQ(s.statistics.iterations, iteration);
    means.push_back(meanRadiosity(s));
    pullErrors.push_back(pass1test::worstPullError(s));
    incremental.push_back(s.statistics.incrementalIterations);
    if (iteration == 3) {  // the preview renders from the const solution mid-solve
      FirstPassImageSettings image;
      image.width = 24;
      image.height = 16;
      image.samplesPerPixel = 1;
      const RenderedImage preview = renderFirstPassImage(scene, s, insideTheFurnace(), image);
      const ImageLayer* beauty = preview.findLayer("");
      for (size_t i = 0; i < beauty->pixels.size(); i += 4) previewMean += beauty->pixels[i];
      previewMean /= double(image.width * image.height);
    }
  });
  ASSERT_EQ(seen.size(), final.statistics.iterations);
  ASSERT_GE(seen.size(), 4u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], uint32_t(i + 1));
  // Consistent: every interior element holds its children's average (float rounding only).
  for (size_t i = 0; i < pullErrors.size(); ++i) EXPECT_LT(pullErrors[i], 1e-4) << "iteration " << i + 1;
  // Incremental steps only add light: the mean radiosity never falls while they run, and
  // it heads for B = E / (1 - rho) = 2 W/m^2 (sum over RGB / 3).
  for (size_t i = 1; i < means.size(); ++i) {
    if (incremental[i] != i + 1) break;
    EXPECT_GE(means[i], means[i - 1] * (1 - 1e-6)) << "iteration " << i + 1;
  }
  EXPECT_GT(means.back(), 0.0);
  EXPECT_NEAR(means.back(), meanRadiosity(final), 1e-6 * meanRadiosity(final));  // the last one is the result
  EXPECT_NEAR(means.back(), 2.0, 0.02 * 2.0);
  EXPECT_LT(means.front(), means.back());  // the first iteration is only direct light
  // The preview shows the solution as it was: emission 1/pi plus rho H / pi, at most 2/pi.
  EXPECT_GT(previewMean, 1.0 / kPi);
  EXPECT_LT(previewMean, 2.0 / kPi * 1.02);
}

TEST(Pass1Progressive, FirstPassImageHasAlbedoNormalAndDepthLayers) {
  RenderScene scene(furnace(Rgb(0.25f, 0.5f, 0.75f)));
  Pass1Settings settings;
  settings.particles = 200'000;
  const Pass1Solution s = solvePass1(scene, settings);
  FirstPassImageSettings image;
  image.width = 33;  // odd: the centre pixel's ray is the optical axis
  image.height = 21;
  image.samplesPerPixel = 1;
  const Camera camera = insideTheFurnace();
  const RenderedImage result = renderFirstPassImage(scene, s, camera, image);
  for (const char* name : {"", "albedo", "N", "Z", "elements"}) ASSERT_NE(result.findLayer(name), nullptr) << name;
  const ImageLayer& albedo = *result.findLayer("albedo");
  const ImageLayer& normal = *result.findLayer("N");
  const ImageLayer& depth = *result.findLayer("Z");
  EXPECT_EQ(albedo.channels, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_EQ(normal.channels, (std::vector<std::string>{"X", "Y", "Z"}));
  EXPECT_EQ(depth.channels, (std::vector<std::string>{"Z"}));
  const size_t pixels = size_t(image.width) * image.height;
  for (size_t p = 0; p < pixels; ++p) {
    EXPECT_FLOAT_EQ(albedo.pixels[3 * p], 0.25f);
    EXPECT_FLOAT_EQ(albedo.pixels[3 * p + 1], 0.5f);
    EXPECT_FLOAT_EQ(albedo.pixels[3 * p + 2], 0.75f);
    const Vec3 n{normal.pixels[3 * p], normal.pixels[3 * p + 1], normal.pixels[3 * p + 2]};
    EXPECT_NEAR(length(n), 1.0f, 1e-5f);
    // Axis-aligned walls: one component is +-1, and the normal faces the camera (inside).
    EXPECT_NEAR(std::max({std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)}), 1.0f, 1e-5f);
    EXPECT_GT(depth.pixels[p], 0.0f);
    EXPECT_LT(depth.pixels[p], std::sqrt(3.0f));
  }
  // The centre pixel looks straight at the wall z = 0 from z = 0.9.
  const size_t centre = size_t(image.height / 2) * image.width + size_t(image.width / 2);
  EXPECT_NEAR(normal.pixels[3 * centre + 2], 1.0f, 1e-6f);
  EXPECT_NEAR(depth.pixels[centre], 0.9f, 1e-4f);
  auto meta = [&](const std::string& key) {
    for (const auto& [k, v] : result.metadata)
      if (k == key) return v;
    return std::string("<missing>");
  };
  EXPECT_EQ(meta("method"), "firstpass");
  EXPECT_EQ(meta("shading"), "smooth");
  EXPECT_EQ(meta("pass1Particles"), std::to_string(s.statistics.particles));
  EXPECT_EQ(meta("pass1Iterations"), std::to_string(s.statistics.iterations));
  EXPECT_EQ(meta("pass1Elements"), std::to_string(s.hierarchy.elements().size()));
  EXPECT_EQ(meta("pass1Links"), std::to_string(s.links.size()));
  image.smooth = false;
  const RenderedImage flat = renderFirstPassImage(scene, s, camera, image);
  bool flatTagged = false;
  for (const auto& [k, v] : flat.metadata) flatTagged |= k == "shading" && v == "flat";
  EXPECT_TRUE(flatTagged);
}

}  // namespace
}  // namespace twopass
