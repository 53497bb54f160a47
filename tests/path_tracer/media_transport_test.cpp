// The path tracer through participating media, against answers known without it:
// Beer-Lambert through a slab, the volumetric white furnace, single scattering from a point
// light against quadrature of its integral, next-event estimation, phase sampling and MIS
// against each other, and a medium of sigma 0 against empty space.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <tbb/task_arena.h>

#include "media/homogeneous_medium.h"
#include "path_tracer/path_integrator.h"
#include "scene/scene_builder.h"
#include "tests/path_tracer/media_test.h"
#include "tests/path_tracer/test_scenes.h"

namespace twopass {
namespace {

using test::addMediumMaterial;
using test::diffuse;
using test::estimatePixels;
using test::homogeneous;
using test::lookAt;
using test::PixelEstimate;

PathTracerSettings tiny(int width, int height, int maxDepth = 64, uint64_t seed = 1) {
  PathTracerSettings settings;
  settings.width = width;
  settings.height = height;
  settings.maxDepth = maxDepth;
  settings.seed = seed;
  return settings;
}

double maxAbs(const std::vector<double>& values) {
  double m = 0;
  for (double v : values) m = std::max(m, std::fabs(v));
  return m;
}

// An emitter of radiance 1 in the plane z = 0 facing +z, a slab z in [1, 2] of `medium`
// (index-matched box) in front of it, the camera at z = 5 looking down -z.
SceneDescription slabBeforeEmitter(HomogeneousMedium medium) {
  SceneDescription scene;
  const uint32_t emitter = addMaterial(scene, diffuse(Rgb(0.0f), Rgb(1.0f)));
  addQuad(scene, {-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}, emitter, "emitter");
  addBox(scene, {-10, -10, 1}, {10, 10, 2}, addMediumMaterial(scene, std::move(medium)), false, "slab");
  return scene;
}
const Camera kSlabCamera = lookAt({0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 0.6f);

TEST(PathMedia, AnAbsorbingSlabTransmitsExactlyBeerLambert) {
  const Rgb sigmaA{0.5f, 1.0f, 2.0f};
  const RenderScene scene(slabBeforeEmitter(homogeneous("ink", sigmaA, Rgb(0.0f))));
  int checked = 0;
  estimatePixels(scene, kSlabCamera, tiny(8, 6), 8, [&](const PathSample& sample, const Ray& ray) {
    const float pathLength = 1.0f / std::fabs(ray.direction.z);  // through the 1 m slab
    for (int c = 0; c < 3; ++c) {
      // An absorber has no free flight to sample: every sample is the exact answer.
      EXPECT_NEAR(sample.radiance[c] / std::exp(-sigmaA[c] * pathLength), 1.0f, 2e-5f) << c;
    }
    EXPECT_EQ(sample.volume, Rgb(0.0f));  // nothing scatters
    ++checked;
  });
  EXPECT_EQ(checked, 8 * 6 * 8);
}

TEST(PathMedia, AScatteringSlabTransmitsBeerLambertOnAverage) {
  // Depth 0 shows emitters only: the light that crosses the slab without any collision,
  // estimated through free flights sampled with one-sample MIS over the channels.
  const Rgb sigmaA{0.1f, 0.3f, 0.2f}, sigmaS{0.9f, 0.4f, 1.6f};
  const RenderScene scene(slabBeforeEmitter(homogeneous("milk", sigmaA, sigmaS, 0.5f)));
  double sum[3] = {0, 0, 0}, squares[3] = {0, 0, 0}, expected[3] = {0, 0, 0};
  int n = 0;
  estimatePixels(scene, kSlabCamera, tiny(8, 6, 0), 256, [&](const PathSample& sample, const Ray& ray) {
    const float pathLength = 1.0f / std::fabs(ray.direction.z);
    for (int c = 0; c < 3; ++c) {
      sum[c] += sample.radiance[c];
      squares[c] += double(sample.radiance[c]) * sample.radiance[c];
      expected[c] += std::exp(-(sigmaA[c] + sigmaS[c]) * pathLength);
    }
    ++n;
  });
  for (int c = 0; c < 3; ++c) {
    const double mean = sum[c] / n, standardError = std::sqrt((squares[c] / n - mean * mean) / (n - 1));
    EXPECT_LT(std::fabs(mean - expected[c] / n), 4.0 * standardError) << c << ": " << mean << " vs " << expected[c] / n;
  }
}

// The white furnace of REFERENCES.md (walls of albedo 0.5 emitting 0.5: radiance 1
// everywhere) holding a non-absorbing coloured forward-scattering sphere in a weakly
// scattering room air: every pixel stays 1, seen from inside the sphere and from outside.
SceneDescription volumetricFurnace() {
  SceneDescription scene = test::furnaceBox(0.5f, 0.5f);
  test::addIcosphere(scene, {0.5f, 0.5f, 0.5f}, 0.3f, 2,
                     addMediumMaterial(scene, homogeneous("cloud", Rgb(0.0f), Rgb(2.0f, 5.0f, 10.0f), 0.6f)));
  scene.media.push_back(homogeneous("air", Rgb(0.0f), Rgb(0.5f), -0.3f));
  scene.sceneMedium = MediumIndex(scene.media.size() - 1);
  return scene;
}

TEST(PathMedia, AVolumetricFurnaceIsUniform) {
  const RenderScene scene(volumetricFurnace());
  for (const Camera& camera : {lookAt({0.5f, 0.5f, 0.5f}, {0, 0, 1}, {0, 1, 0}, 1.2f),
                               lookAt({0.1f, 0.15f, 0.9f}, {0.4f, 0.35f, -0.4f}, {0, 1, 0}, 0.8f)}) {
    const std::vector<PixelEstimate> pixels = estimatePixels(scene, camera, tiny(8, 8), 128);
    const std::vector<PixelEstimate> exact(pixels.size(), PixelEstimate{{1, 1, 1}, {0, 0, 0}});
    // Every pixel and channel within noise of 1 (z over 3 x 64 values: 5 is a 1e-4 event
    // for all of them), and so is the image's mean.
    EXPECT_LT(maxAbs(test::zScores(pixels, exact)), 5.0);
    for (int c = 0; c < 3; ++c) {
      EXPECT_LT(std::fabs(test::imageMeanZ(pixels, exact, c)), 4.0) << c;
    }
  }
}

// Single scattering (depth 1) from a point light at the origin in a box of medium, along a
// camera ray: the integral over s of T(s) sigma_s p(theta) I T(r) / r^2. Substituting
// s = closest + h tan(phi) (h the ray's distance from the light) turns ds / r^2 into
// dphi / h, so Simpson's rule over phi is accurate however closely the ray passes the light.
Rgb singleScattering(const Ray& ray, const HomogeneousMedium& medium, float halfSize) {
  double exit = kInfinity;
  for (int axis = 0; axis < 3; ++axis) {
    const float d = ray.direction[axis];
    if (d != 0.0f) exit = std::min(exit, double(((d > 0 ? halfSize : -halfSize) - ray.origin[axis]) / d));
  }
  const Vec3 o = ray.origin, d = ray.direction;
  const double closest = -dot(o, d);
  const double h = length(o + d * float(closest));
  const double phi0 = std::atan2(-closest, h), phi1 = std::atan2(exit - closest, h);
  const double g = medium.g;
  const Rgb sigmaT = medium.sigmaT();
  const int intervals = 400;
  const double step = (phi1 - phi0) / intervals;
  double sum[3] = {0, 0, 0};
  for (int i = 0; i <= intervals; ++i) {
    const double phi = phi0 + i * step, s = closest + h * std::tan(phi);
    const double px = o.x + d.x * s, py = o.y + d.y * s, pz = o.z + d.z * s;
    const double r = std::sqrt(px * px + py * py + pz * pz);
    const double cosTheta = -(px * d.x + py * d.y + pz * d.z) / r;  // light travels p / r, then -d
    const double hg = (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * cosTheta, 1.5));
    const double weight = (i == 0 || i == intervals ? 1 : (i % 2 ? 4 : 2)) * step / 3;
    for (int c = 0; c < 3; ++c) sum[c] += weight * std::exp(-sigmaT[c] * (s + r)) * medium.sigmaS[c] * hg / h;
  }
  return {float(sum[0]), float(sum[1]), float(sum[2])};
}

// Rays passing the light at 0.25 to 0.55 m, and (a wider view) down to a few millimetres,
// where free-flight distances alone leave fireflies and equiangular sampling does not.
TEST(PathMedia, SingleScatteringFromAPointLightMatchesQuadrature) {
  const HomogeneousMedium haze = homogeneous("haze", Rgb(0.02f, 0.05f, 0.1f), Rgb(0.1f, 0.2f, 0.3f), 0.5f);
  const float halfSize = 4.0f;
  SceneDescription description;
  addBox(description, Vec3(-halfSize), Vec3(halfSize), addMediumMaterial(description, haze), false, "haze");
  PunctualLight light;
  light.name = "point";
  light.intensity = Rgb(1.0f);
  description.lights.push_back(light);
  const RenderScene scene(std::move(description));
  for (const float fov : {0.1f, 0.35f}) {
    // From inside the medium (found, not assumed).
    const Camera camera = lookAt({-3, 0.4f, 0}, {1, 0, 0}, {0, 1, 0}, fov);
    double difference[3] = {0, 0, 0}, squares[3] = {0, 0, 0}, reference[3] = {0, 0, 0};
    int n = 0;
    estimatePixels(scene, camera, tiny(6, 4, 1), 1024, [&](const PathSample& sample, const Ray& ray) {
      EXPECT_EQ(sample.volume, sample.radiance);  // all of it is light scattered in the medium
      const Rgb quadrature = singleScattering(ray, haze, halfSize);
      for (int c = 0; c < 3; ++c) {
        const double error = double(sample.radiance[c]) - quadrature[c];
        difference[c] += error;
        squares[c] += error * error;
        reference[c] += quadrature[c];
      }
      ++n;
    });
    for (int c = 0; c < 3; ++c) {
      const double bias = difference[c] / n, standardError = std::sqrt((squares[c] / n - bias * bias) / (n - 1));
      EXPECT_LT(std::fabs(bias), 4.0 * standardError) << "fov " << fov << " channel " << c;
      // The power to see a bias of 6% (without equiangular sampling the wide view's standard
      // error was 30% of the answer: rare collisions near the light).
      EXPECT_LT(standardError, 0.015 * reference[c] / n) << "fov " << fov << " channel " << c;
    }
  }
}

// Sunlight (a directional light) on a wide slab of thin medium, seen from above at depth 1:
// REFERENCES.md's single scattering reflected by a slab, L = a p F mu0 / (mu0 + mu)
// [1 - exp(-tau (1 / mu0 + 1 / mu))], per camera ray. Most free flights cross so thin a slab
// without a collision: the forced distances are what keep this estimate's noise low.
TEST(PathMedia, SingleScatteringOfSunlightInASlabMatchesTheClosedForm) {
  const HomogeneousMedium dust = homogeneous("dust", Rgb(0.01f, 0.02f, 0.03f), Rgb(0.2f, 0.25f, 0.3f), 0.4f);
  SceneDescription description;
  addBox(description, {-60, 0, -60}, {60, 1, 60}, addMediumMaterial(description, dust), false, "slab");
  PunctualLight sun;
  sun.name = "sun";
  sun.kind = PunctualKind::Directional;
  sun.direction = normalize(Vec3(0.5f, -1.0f, 0.2f));  // the way the light travels
  sun.intensity = Rgb(3.0f);
  description.lights.push_back(sun);
  const RenderScene scene(std::move(description));
  const Camera camera = lookAt({0, 3, -2}, {0, -1, 0.6f}, {0, 1, 0}, 0.2f);
  const float mu0 = -sun.direction.y, g = dust.g;
  double difference[3] = {0, 0, 0}, squares[3] = {0, 0, 0}, reference[3] = {0, 0, 0};
  int n = 0;
  estimatePixels(scene, camera, tiny(8, 6, 1), 256, [&](const PathSample& sample, const Ray& ray) {
    const double mu = -ray.direction.y, cosTheta = dot(sun.direction, -ray.direction);
    const double phase = (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * cosTheta, 1.5));
    for (int c = 0; c < 3; ++c) {
      const double albedo = dust.sigmaS[c] / dust.sigmaT()[c], tau = dust.sigmaT()[c];
      const double exact = albedo * phase * 3.0 * mu0 / (mu0 + mu) * (1 - std::exp(-tau * (1 / mu0 + 1 / mu)));
      const double error = sample.radiance[c] - exact;
      difference[c] += error;
      squares[c] += error * error;
      reference[c] += exact;
    }
    ++n;
  });
  for (int c = 0; c < 3; ++c) {
    const double bias = difference[c] / n, standardError = std::sqrt((squares[c] / n - bias * bias) / (n - 1));
    EXPECT_LT(std::fabs(bias), 4.0 * standardError + 1e-4 * reference[c] / n) << c;
    EXPECT_LT(standardError, 0.01 * reference[c] / n) << c;  // it would see a bias of 4%
  }
}

// A fog box with a lamp near its top and a diffuse floor: paths with surface and medium
// vertices, where each light strategy alone must give what MIS gives.
SceneDescription foggyRoom() {
  SceneDescription scene;
  addBox(scene, Vec3(0.0f), Vec3(2.0f), addMaterial(scene, diffuse(Rgb(0.6f, 0.5f, 0.4f))), true, "room");
  const uint32_t lamp = addMaterial(scene, diffuse(Rgb(0.0f), Rgb(8.0f)));
  addQuad(scene, {0.7f, 1.9f, 0.7f}, {1.3f, 1.9f, 0.7f}, {1.3f, 1.9f, 1.3f}, {0.7f, 1.9f, 1.3f}, lamp, "lamp");
  addBox(scene, {0.2f, 0.2f, 0.2f}, {1.8f, 1.6f, 1.8f},
         addMediumMaterial(scene, homogeneous("fog", Rgb(0.1f), Rgb(0.5f, 0.8f, 1.2f), 0.4f)), false, "fog");
  return scene;
}
const Camera kFoggyCamera = lookAt({1.0f, 1.0f, 1.95f}, {0, -0.2f, -1}, {0, 1, 0}, 1.2f);

TEST(PathMedia, NextEventPhaseSamplingAndMisAgree) {
  const RenderScene scene(foggyRoom());
  PathTracerSettings settings = tiny(8, 8, 4);
  const auto mis = estimatePixels(scene, kFoggyCamera, settings, 256);
  settings.lightStrategy = LightStrategy::NextEventOnly;
  settings.seed = 2;
  const auto nextEvent = estimatePixels(scene, kFoggyCamera, settings, 256);
  settings.lightStrategy = LightStrategy::ScatteringOnly;
  settings.seed = 3;
  const auto scattering = estimatePixels(scene, kFoggyCamera, settings, 1024);
  for (const auto* other : {&nextEvent, &scattering}) {
    const std::vector<double> z = test::zScores(mis, *other);
    EXPECT_LT(maxAbs(z), 5.0);
    const auto large = std::count_if(z.begin(), z.end(), [](double v) { return std::fabs(v) > 3.0; });
    EXPECT_LE(large, 3) << "of " << z.size();  // expected 0.5 at 0.27% each
    for (int c = 0; c < 3; ++c) EXPECT_LT(std::fabs(test::imageMeanZ(mis, *other, c)), 4.0) << c;
  }
}

TEST(PathMedia, AMediumOfSigmaZeroIsEmptySpace) {
  const Camera camera = lookAt({0.278f, 0.273f, -0.8f}, {0, 0, 1}, {0, 1, 0}, 0.69f);
  const RenderScene empty(test::cornellBoxWithoutBlocks(Rgb(17, 12, 4), 0.73f));
  SceneDescription withVolume = test::cornellBoxWithoutBlocks(Rgb(17, 12, 4), 0.73f);
  addBox(withVolume, {0.1f, 0.05f, 0.1f}, {0.45f, 0.4f, 0.45f},
         addMediumMaterial(withVolume, homogeneous("nothing", Rgb(0.0f), Rgb(0.0f))), false, "nothing");
  const RenderScene volume(std::move(withVolume));
  const auto a = estimatePixels(empty, camera, tiny(8, 8), 256);
  const auto b = estimatePixels(volume, camera, tiny(8, 8, 64, 2), 256);
  EXPECT_LT(maxAbs(test::zScores(a, b)), 5.0);
  for (int c = 0; c < 3; ++c) EXPECT_LT(std::fabs(test::imageMeanZ(a, b, c)), 4.0) << c;
}

TEST(PathMedia, ImagesWithMediaAreTheSameOnAnyThreadCountAndHaveAVolumeLayer) {
  const RenderScene scene(foggyRoom());
  PathTracerSettings settings = tiny(20, 18);
  settings.samplesPerPixel = 4;
  const auto render = [&](int threads) {
    tbb::task_arena arena(threads);
    PathRenderResult result;
    arena.execute([&] { result = renderPathTraced(scene, kFoggyCamera, settings, CancelToken{}, nullptr); });
    return result;
  };
  const PathRenderResult one = render(1), two = render(2);
  ASSERT_EQ(one.image.layers.size(), two.image.layers.size());
  for (size_t l = 0; l < one.image.layers.size(); ++l)
    EXPECT_EQ(one.image.layers[l].pixels, two.image.layers[l].pixels) << "layer '" << one.image.layers[l].name << "'";
  const ImageLayer* beauty = one.image.findLayer("");
  const ImageLayer* volume = one.image.findLayer("volume");
  ASSERT_NE(volume, nullptr);
  double volumeSum = 0, beautySum = 0;
  for (size_t p = 0; p < size_t(settings.width * settings.height); ++p) {
    for (int c = 0; c < 3; ++c) {
      const float v = volume->pixels[3 * p + size_t(c)], b = beauty->pixels[4 * p + size_t(c)];
      EXPECT_LE(v, b * (1 + 1e-6f) + 1e-7f);  // a part of the beauty
      volumeSum += v;
      beautySum += b;
    }
  }
  EXPECT_GT(volumeSum, 0.2 * beautySum);  // the fog fills most of the view

  // A scene without media writes no volume layer.
  const RenderScene clear(test::cornellBoxWithoutBlocks(Rgb(17, 12, 4), 0.73f));
  const PathRenderResult plain = renderPathTraced(clear, kFoggyCamera, settings, CancelToken{}, nullptr);
  EXPECT_EQ(plain.image.findLayer("volume"), nullptr);
}

}  // namespace
}  // namespace twopass
