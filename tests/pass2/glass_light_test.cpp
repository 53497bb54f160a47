#include "pass2_gather/glass_light.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "materials/bsdf.h"
#include "core/sampling.h"
#include "pass2_test_util.h"
#include "scene/light_sampler.h"
#include "scene/scene_builder.h"

namespace twopass {
namespace {

Material glassMaterial() { return pass2test::specularMaterial("glass", MaterialKind::Dielectric, Rgb(1.0f)); }

// Two emitters facing down over the origin, the small near one in front of part of the far
// one, and a glass box off to the side (the technique needs glass in the scene).
SceneDescription stackedLights() {
  SceneDescription d;
  const uint32_t near = addMaterial(d, test::diffuse(Rgb(0.0f), Rgb(3.0f)));
  const uint32_t far = addMaterial(d, test::diffuse(Rgb(0.0f), Rgb(1.0f)));
  addQuad(d, {-0.3f, 1, -0.3f}, {0.3f, 1, -0.3f}, {0.3f, 1, 0.3f}, {-0.3f, 1, 0.3f}, near, "near");  // facing down
  addQuad(d, {-1.5f, 2, -1.5f}, {1.5f, 2, -1.5f}, {1.5f, 2, 1.5f}, {-1.5f, 2, 1.5f}, far, "far");
  addBox(d, {3, 0, 3}, {3.1f, 0.1f, 3.1f}, addMaterial(d, glassMaterial()), false, "glass");
  return d;
}

// The direction density sums pdfDirect over every emitter the straight line crosses, so it
// integrates to 1 over the sphere when every light can be chosen (each light's choice
// probability times its own integral, 1). Counting only the first crossing would give
// 1 - P(far) x (share of the far light's solid angle behind the near one): 0.858 here.
TEST(Pass2GlassLight, DirectionPdfIntegratesToOneOverTheSphere) {
  const RenderScene scene(stackedLights());
  const LightSampler lights(scene);
  const GlassLight glass(scene, lights);
  ASSERT_TRUE(glass.enabled());
  const Vec3 origin{0.1f, 0.0f, -0.05f};
  constexpr int kCells = 1024;  // stratified over (cos theta, phi): uniform on the sphere
  double integral = 0;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      const Vec3 w = sampleUniformSphere({(float(i) + 0.5f) / kCells, (float(j) + 0.5f) / kCells});
      integral += glass.directionPdf(origin, w);
    }
  integral *= 4.0 * kPi / (double(kCells) * kCells);
  std::printf("integral of the direction pdf over the sphere: %.5f\n", integral);
  EXPECT_NEAR(integral, 1.0, 0.005);
}

// Light through a flat pane: the ray leaves parallel, and brings back L (1 - F)^2 with the
// exact Fresnel reflectance at the angle of incidence (the same at the exit, by symmetry);
// the gather's probability of the same two refractions is (1 - F)^2 too.
TEST(Pass2GlassLight, FollowsAPaneWithFresnelTransmittance) {
  SceneDescription d;
  const Rgb radiance(5.0f, 4.0f, 3.0f);
  const uint32_t lamp = addMaterial(d, test::diffuse(Rgb(0.0f), radiance));
  addQuad(d, {-50, 2, -50}, {50, 2, -50}, {50, 2, 50}, {-50, 2, 50}, lamp, "lamp");  // facing down
  addBox(d, {-40, 1, -40}, {40, 1.01f, 40}, addMaterial(d, glassMaterial()), false, "pane");
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  const GlassLight glass(scene, lights);
  for (const float degrees : {0.0f, 40.0f, 70.0f}) {
    const float theta = degrees * float(kPi) / 180.0f;
    const Ray ray{{0, 0.1f, 0}, {std::sin(theta), std::cos(theta), 0}};
    const std::optional<Hit> hit = scene.intersect(ray);
    ASSERT_TRUE(hit && glass.isGlass(hit->triangle));
    uint32_t rays = 0;
    const LightThroughGlass through = glass.follow(ray, *hit, GlassLight::kMaxInterfaces, &rays);
    const float transmitted = 1.0f - fresnelDielectric(std::cos(theta), 1.0f, 1.5f);
    const float expected = transmitted * transmitted;
    EXPECT_EQ(rays, 2u);
    EXPECT_NEAR(through.choiceProbability, expected, 1e-5f) << degrees;
    EXPECT_NEAR(through.radiance.x, radiance.x * expected, 1e-4f) << degrees;
    EXPECT_NEAR(through.radiance.z, radiance.z * expected, 1e-4f) << degrees;
    EXPECT_FALSE(through.bent) << degrees;  // out of the pane as it went in
  }
}

// Through curved glass the ray leaves bent (SpecularChain::undeviated): light the caustic
// stand-in of final may hold instead.
TEST(Pass2GlassLight, SaysWhenTheGlassBentTheRay) {
  SceneDescription d;
  const uint32_t lamp = addMaterial(d, test::diffuse(Rgb(0.0f), Rgb(5.0f)));
  addQuad(d, {-50, 2, -50}, {50, 2, -50}, {50, 2, 50}, {-50, 2, 50}, lamp, "lamp");  // facing down
  test::addIcosphere(d, {0, 1, 0}, 0.5f, 3, addMaterial(d, glassMaterial()));
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  const GlassLight glass(scene, lights);
  const Ray ray{{0.2f, 0.1f, 0.1f}, normalize(Vec3{0.05f, 1.0f, 0.0f})};  // off the sphere's centre
  const std::optional<Hit> hit = scene.intersect(ray);
  ASSERT_TRUE(hit && glass.isGlass(hit->triangle));
  uint32_t rays = 0;
  const LightThroughGlass through = glass.follow(ray, *hit, GlassLight::kMaxInterfaces, &rays);
  ASSERT_FALSE(isBlack(through.radiance));
  EXPECT_TRUE(through.bent);
}

// Under the glass cover every shadow ray towards the lamp is blocked: the gather alone finds
// the lamp, through the cover, with weight 1. With the glass light both modes keep their mean
// (the same estimator of the same integral, as the per-pixel test against the path tracer
// also checks for guided) and lose most of their noise.
TEST(Pass2GlassLight, KeepsTheMeanAndCutsTheNoiseUnderAGlassCover) {
  const RenderScene scene(pass2test::cornellBoxWithGlassCover());
  const Pass1Solution solution = pass2test::solve(scene, 200'000);
  constexpr int kSeeds = 8;
  for (const GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
    pass2test::PixelStatistics stats[2];
    for (int on = 0; on < 2; ++on) {
      std::vector<RenderedImage> images;
      for (int k = 0; k < kSeeds; ++k) {
        Pass2Settings s = pass2test::pass2Settings(mode, 24, 24, 16, 40 + uint64_t(k));
        s.glassLight = on == 1;
        images.push_back(pass2test::renderPass2(scene, solution, pass2test::kCornellCamera, s).image);
      }
      stats[on] = pass2test::statistics(images);
    }
    double noise[2] = {0, 0};
    for (int on = 0; on < 2; ++on)
      for (const double v : stats[on].varianceOfMean) noise[on] += v;
    const pass2test::MeanComparison means = pass2test::compareImageMeans(stats[0].imageMeans, stats[1].imageMeans);
    std::printf("%s: image mean off %.5f, on %.5f (z %.2f); pixel variance off / on %.2f\n",
                mode == GatherMode::Final ? "final" : "guided", means.a, means.b, means.z, noise[0] / noise[1]);
    EXPECT_LT(std::fabs(means.z), 4.0);
    EXPECT_GT(noise[0] / noise[1], 1.8);
  }
}

// Under a depth limit the technique may make only paths the gather can make too: k refractions
// from a vertex at depth d put the emitter at depth d + k + 1, beyond --max-depth for the second
// bounce's light through the cover at a limit of 3 (the first bounce's is at depth 3), and
// beyond it for both at a limit of 2. Such paths count for neither technique, so the image
// mean must not change with the technique on. Counting them, it was 24% brighter at a limit
// of 3 and 95% at 2.
TEST(Pass2GlassLight, KeepsTheMeanUnderADepthLimit) {
  const RenderScene scene(pass2test::cornellBoxWithGlassCover());
  const Pass1Solution solution = pass2test::solve(scene, 100'000);
  pass2test::expectGuidedMeanKeptUnderDepthLimits(scene, solution, 8, 16, 70,
                                                  [](Pass2Settings& s, bool on) { s.glassLight = on; });
}

// The technique draws no random numbers of its own: images stay a function of (seed, pixel,
// sample), whatever the thread count.
TEST(Pass2GlassLight, OneAndTwoThreadsGiveBitIdenticalImagesUnderAGlassCover) {
  const RenderScene scene(pass2test::cornellBoxWithGlassCover());
  const Pass1Solution solution = pass2test::solve(scene, 100'000);
  for (const GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
    const Pass2Settings s = pass2test::pass2Settings(mode, 40, 24, 4, 3);
    const Pass2RenderResult one = pass2test::renderPass2(scene, solution, pass2test::kCornellCamera, s, 1);
    const Pass2RenderResult two = pass2test::renderPass2(scene, solution, pass2test::kCornellCamera, s, 2);
    ASSERT_EQ(one.image.layers.size(), two.image.layers.size());
    for (size_t l = 0; l < one.image.layers.size(); ++l)
      EXPECT_EQ(one.image.layers[l].pixels, two.image.layers[l].pixels) << "layer '" << one.image.layers[l].name << "'";
    EXPECT_EQ(one.raysTraced, two.raysTraced);
  }
}

}  // namespace
}  // namespace twopass
