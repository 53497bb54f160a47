// The rough first-pass image: the furnace shows B / pi everywhere, smooth shading has no
// cracks at T-junctions, and the elements layer shows the refinement.
#include <gtest/gtest.h>

#include <set>

#include "core/rng.h"
#include "pass1_hmcr/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"

namespace twopass {
namespace {

TEST(Pass1FirstPassImage, FurnaceShowsRadiosityOverPiEverywhere) {
  SceneDescription d;
  addMaterial(d, pass1test::diffuse(Rgb(0.5f), Rgb(kInvPi)));
  addBox(d, {0, 0, 0}, {1, 1, 1}, 0, true, "room");
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 1'000'000;
  Pass1Solution s = solvePass1(scene, settings);
  Camera camera;
  camera.position = {0.5f, 0.5f, 0.9f};
  camera.forward = {0, 0, -1};
  camera.up = {0, 1, 0};
  camera.yfov = 1.2f;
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

TEST(Pass1FirstPassImage, SmoothShadingHasNoCracksAtTJunctions) {
  RenderScene scene(pass1test::cornellBox(true));
  Pass1Settings settings;
  settings.particles = 400'000;
  Pass1Solution s = solvePass1(scene, settings);
  s.buildCornerValues();
  const auto& d = scene.description();
  const uint32_t floorTriangle = d.objects[pass1test::objectNamed(d, "floor")].firstTriangle;
  // Pairs of points 1e-5 apart (in barycentrics) all over a floor triangle, which holds
  // leaves of many sizes: the smooth value may change only by its gradient times the step,
  // the flat value jumps at every leaf edge it crosses.
  double smoothJump = 0, flatJump = 0, largest = 0;
  RandomStream rng(5, 0, 0);
  for (int i = 0; i < 40000; ++i) {
    Vec2 b = rng.next2D();
    if (b.x + b.y > 0.98f) b = {0.98f - b.x * 0.98f, 0.98f - b.y * 0.98f};
    const float step = 1e-5f;
    const Rgb a = s.smoothIrradiance(floorTriangle, b.x, b.y, true);
    const Rgb c = s.smoothIrradiance(floorTriangle, b.x + step, b.y, true);
    smoothJump = std::max(smoothJump, double(std::fabs(luminance(a) - luminance(c))));
    const Rgb fa = s.irradianceOf(s.leafAt(floorTriangle, b.x, b.y, true));
    const Rgb fc = s.irradianceOf(s.leafAt(floorTriangle, b.x + step, b.y, true));
    flatJump = std::max(flatJump, double(std::fabs(luminance(fa) - luminance(fc))));
    largest = std::max(largest, double(luminance(a)));
  }
  ASSERT_GT(largest, 0.0);
  EXPECT_GT(flatJump, 0.02 * largest);     // the test does cross element edges
  EXPECT_LT(smoothJump, 1e-3 * largest);   // and the smooth value does not jump there
}

}  // namespace
}  // namespace twopass
