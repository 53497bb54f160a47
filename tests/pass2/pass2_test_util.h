// Scenes, pass-1 solutions and image statistics shared by the pass-2 tests.
#pragma once

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "../pass1/pass1_test_scenes.h"
#include "../path_tracer/test_scenes.h"
#include "image/rendered_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass2_gather/gather_integrator.h"
#include "path_tracer/path_integrator.h"
#include "scene/scene_builder.h"

namespace twopass::pass2test {

inline const Camera kCornellCamera = test::lookAt({0.278f, 0.273f, -0.8f}, {0, 0, 1}, {0, 1, 0}, 0.686f);

inline Pass1Solution solve(const RenderScene& scene, uint64_t particles, uint64_t seed = 1) {
  Pass1Settings settings;
  settings.particles = particles;
  settings.seed = seed;
  return solvePass1(scene, settings);
}

// A mirror or glass material.
inline Material specularMaterial(const std::string& name, MaterialKind kind, Rgb baseColor, float ior = 1.5f) {
  Material m;
  m.name = name;
  m.kind = kind;
  m.baseColor = baseColor;
  m.ior = ior;
  return m;
}

// The Cornell box with the tall block turned into an ideal mirror (reflectance 0.9).
inline SceneDescription cornellBoxWithMirrorBlock() {
  SceneDescription d = pass1test::cornellBox(true);
  const uint32_t id = addMaterial(d, specularMaterial("mirror", MaterialKind::Mirror, Rgb(0.9f)));
  for (const SceneObject& o : d.objects)
    if (o.name.rfind("tall-", 0) == 0)
      for (uint32_t t = o.firstTriangle; t < o.firstTriangle + o.triangleCount; ++t) d.geometry.materialIds[t] = id;
  return d;
}

// The Cornell box (with blocks) whose lamp is covered by a 1 cm glass block (ior 1.5) from the
// lamp down, 15 mm wider than it on every side: ordinary next-event estimation is blocked by
// the glass from everywhere in the room. Light from the lamp that enters the block's top
// spreads at most 9 mm sideways in it (the critical angle), so none meets its sides; the
// ceiling over the rest of its top is black, so no light is trapped in the 0.1 mm gap between
// them. (A cover little larger than the lamp, or a white ceiling over the gap, sent light
// where only chance finds it, through the block's edges or by its reflections: fireflies for
// every method that made the per-pixel test meaningless.)
inline SceneDescription cornellBoxWithGlassCover() {
  SceneDescription d = pass1test::cornellBox(true);
  const uint32_t id = addMaterial(d, specularMaterial("glass", MaterialKind::Dielectric, Rgb(1.0f)));
  const float x0 = 0.198f, x1 = 0.358f, z0 = 0.212f, z1 = 0.347f;  // the block; the lamp: x 0.213-0.343, z 0.227-0.332
  addBox(d, Vec3{x0, 0.5388f, z0}, Vec3{x1, 0.5487f, z1}, id, false, "glass-cover");
  const uint32_t black = addMaterial(d, pass1test::diffuse(Rgb(0.0f)));
  const float y = 0.54878f;  // between the block's top and the ceiling, facing down
  const float rim[4][4] = {{x0, x1, z0, 0.227f}, {x0, x1, 0.332f, z1}, {x0, 0.213f, 0.227f, 0.332f}, {0.343f, x1, 0.227f, 0.332f}};
  for (const auto& r : rim)
    addQuad(d, Vec3{r[0], y, r[2]}, Vec3{r[1], y, r[2]}, Vec3{r[1], y, r[3]}, Vec3{r[0], y, r[3]}, black, "cover-rim");
  return d;
}

inline Pass2Settings pass2Settings(GatherMode mode, int width, int height, int spp, uint64_t seed = 1) {
  Pass2Settings s;
  s.mode = mode;
  s.width = width;
  s.height = height;
  s.samplesPerPixel = spp;
  s.seed = seed;
  return s;
}

inline Pass2RenderResult renderPass2(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                     const Pass2Settings& settings, int threads = 2) {
  tbb::task_arena arena(threads);
  Pass2RenderResult result;
  arena.execute([&] { result = renderFinalGather(scene, solution, camera, settings, CancelToken{}, nullptr); });
  return result;
}

inline PathRenderResult renderPath(const RenderScene& scene, const Camera& camera, int width, int height, int spp,
                                   uint64_t seed = 1) {
  PathTracerSettings s;
  s.width = width;
  s.height = height;
  s.samplesPerPixel = spp;
  s.seed = seed;
  return renderPathTraced(scene, camera, s, CancelToken{}, nullptr);
}

// Mean of R, G, B over all pixels of a layer.
inline double layerMean(const RenderedImage& image, const std::string& layer = "") {
  const ImageLayer* l = image.findLayer(layer);
  const size_t channels = l->channels.size();
  double sum = 0;
  for (size_t i = 0; i < l->pixels.size(); ++i)
    if (i % channels < 3) sum += l->pixels[i];
  return sum / (double(image.width) * double(image.height) * 3.0);
}

// Per pixel and channel: mean and variance of the mean over independent images.
struct PixelStatistics {
  std::vector<double> mean, varianceOfMean;
  std::vector<double> imageMeans;  // the mean of each image, for a global test
};

// The image means of two sets of independent renders: each set's average, and the z score of
// their difference (over the standard error from the spread of the means within each set).
struct MeanComparison {
  double a = 0, b = 0, z = 0;
};
inline MeanComparison compareImageMeans(const std::vector<double>& a, const std::vector<double>& b) {
  MeanComparison c;
  for (const double m : a) c.a += m / double(a.size());
  for (const double m : b) c.b += m / double(b.size());
  double spreadA = 0, spreadB = 0;
  for (const double m : a) spreadA += (m - c.a) * (m - c.a) / double(a.size() - 1);
  for (const double m : b) spreadB += (m - c.b) * (m - c.b) / double(b.size() - 1);
  c.z = (c.b - c.a) / std::sqrt(spreadA / double(a.size()) + spreadB / double(b.size()));
  return c;
}

// `guided` renders of the Cornell camera (24 x 24, `spp`, seeds seedBase .. seedBase + seeds - 1)
// with a setting off and on: `set(settings, on)` applies it. Returns the image means compared.
inline MeanComparison compareGuidedOffAndOn(const RenderScene& scene, const Pass1Solution& solution, int seeds,
                                            int spp, uint64_t seedBase,
                                            const std::function<void(Pass2Settings&, bool)>& set) {
  std::vector<double> means[2];
  for (int on = 0; on < 2; ++on) {
    for (int k = 0; k < seeds; ++k) {
      Pass2Settings s = pass2Settings(GatherMode::Guided, 24, 24, spp, seedBase + uint64_t(k));
      set(s, on == 1);
      means[on].push_back(layerMean(renderPass2(scene, solution, kCornellCamera, s).image));
    }
  }
  return compareImageMeans(means[0], means[1]);
}

// A technique (`enable(settings, on)`) must not change guided's image mean under depth limits 2
// and 3: near the limit it may make only paths the gather can make too.
inline void expectGuidedMeanKeptUnderDepthLimits(const RenderScene& scene, const Pass1Solution& solution, int seeds,
                                                 int spp, uint64_t seedBase,
                                                 const std::function<void(Pass2Settings&, bool)>& enable) {
  for (const int maxDepth : {2, 3}) {
    const MeanComparison c = compareGuidedOffAndOn(scene, solution, seeds, spp, seedBase, [&](Pass2Settings& s, bool on) {
      s.maxDepth = maxDepth;
      enable(s, on);
    });
    std::printf("max depth %d: image mean off %.5f, on %.5f (z %.2f)\n", maxDepth, c.a, c.b, c.z);
    EXPECT_LT(std::fabs(c.z), 4.0) << "max depth " << maxDepth;
  }
}

inline PixelStatistics statistics(const std::vector<RenderedImage>& images) {
  PixelStatistics s;
  const size_t k = images.size();
  const size_t values = size_t(images[0].width) * size_t(images[0].height) * 3;
  s.mean.assign(values, 0.0);
  s.varianceOfMean.assign(values, 0.0);
  for (const RenderedImage& image : images) {
    const std::vector<float>& p = image.findLayer("")->pixels;
    for (size_t v = 0; v < values; ++v) s.mean[v] += p[(v / 3) * 4 + v % 3] / double(k);
    s.imageMeans.push_back(layerMean(image));
  }
  for (const RenderedImage& image : images) {
    const std::vector<float>& p = image.findLayer("")->pixels;
    for (size_t v = 0; v < values; ++v) {
      const double d = p[(v / 3) * 4 + v % 3] - s.mean[v];
      s.varianceOfMean[v] += d * d / double(k - 1) / double(k);
    }
  }
  return s;
}

}  // namespace twopass::pass2test
