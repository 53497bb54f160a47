// Orchestration: determinism across thread counts, seeds, budgets, cancellation, layers.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <map>
#include <string>

#include "core/error.h"
#include "path_tracer/path_integrator.h"
#include "scene/render_scene.h"
#include "test_scenes.h"

namespace twopass {
namespace {

using test::diffuse;
using test::lookAt;

const Camera kCornellCamera = lookAt({0.278f, 0.273f, -0.8f}, {0, 0, 1}, {0, 1, 0}, 0.686f);

PathTracerSettings smallSettings(int spp, uint64_t seed = 1) {
  PathTracerSettings s;
  s.width = 40;  // not a multiple of the tile size, to cover partial tiles
  s.height = 24;
  s.samplesPerPixel = spp;
  s.seed = seed;
  return s;
}

PathRenderResult renderWithThreads(const RenderScene& scene, const PathTracerSettings& settings, int threads) {
  tbb::task_arena arena(threads);
  PathRenderResult result;
  arena.execute([&] { result = renderPathTraced(scene, kCornellCamera, settings, CancelToken{}, nullptr); });
  return result;
}

TEST(PathIntegrator, OneAndTwoThreadsGiveBitIdenticalImages) {
  const RenderScene scene(test::cornellBoxWithoutBlocks(Rgb(17.0f, 12.0f, 4.0f), 0.7f));
  const PathRenderResult one = renderWithThreads(scene, smallSettings(8), 1);
  const PathRenderResult two = renderWithThreads(scene, smallSettings(8), 2);
  ASSERT_EQ(one.image.layers.size(), two.image.layers.size());
  for (size_t l = 0; l < one.image.layers.size(); ++l)
    EXPECT_EQ(one.image.layers[l].pixels, two.image.layers[l].pixels) << "layer '" << one.image.layers[l].name << "'";
  EXPECT_EQ(one.raysTraced, two.raysTraced);
}

TEST(PathIntegrator, DifferentSeedsGiveDifferentImagesOfTheSameMean) {
  const RenderScene scene(test::cornellBoxWithoutBlocks(Rgb(17.0f, 12.0f, 4.0f), 0.7f));
  const PathRenderResult a = renderWithThreads(scene, smallSettings(16, 1), 2);
  const PathRenderResult b = renderWithThreads(scene, smallSettings(16, 2), 2);
  const std::vector<float>& pa = a.image.findLayer("")->pixels;
  const std::vector<float>& pb = b.image.findLayer("")->pixels;
  size_t differing = 0;
  for (size_t i = 0; i < pa.size(); i += 4) differing += pa[i] != pb[i];
  EXPECT_GT(differing, pa.size() / 4 / 2);  // most pixels differ
  const double ma = test::meanChannel(a.image, 0), mb = test::meanChannel(b.image, 0);
  EXPECT_NEAR(ma, mb, 0.05 * ma);  // but estimate the same image
}

TEST(PathIntegrator, LayersAndMetadata) {
  // Looking straight at a diffuse wall 2 m away, no lights: depth, normal, albedo are exact.
  SceneDescription description;
  addQuad(description, {-5, -5, 2}, {5, -5, 2}, {5, 5, 2}, {-5, 5, 2}, addMaterial(description, diffuse({0.2f, 0.4f, 0.6f})));
  // The wall faces +z (away from the camera at the origin): the N layer must face the camera.
  const RenderScene scene(std::move(description));
  PathTracerSettings settings = smallSettings(2, 7);
  settings.maxDepth = 3;
  const Camera camera = lookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 0.5f);
  const PathRenderResult result = renderPathTraced(scene, camera, settings, CancelToken{}, nullptr);
  const RenderedImage& image = result.image;
  ASSERT_EQ(image.width, 40);
  ASSERT_EQ(image.height, 24);
  const ImageLayer* beauty = image.findLayer("");
  const ImageLayer* albedo = image.findLayer("albedo");
  const ImageLayer* normal = image.findLayer("N");
  const ImageLayer* depth = image.findLayer("Z");
  ASSERT_TRUE(beauty && albedo && normal && depth);
  EXPECT_EQ(beauty->channels, (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(normal->channels, (std::vector<std::string>{"X", "Y", "Z"}));
  EXPECT_EQ(depth->channels, (std::vector<std::string>{"Z"}));
  // Centre pixel (20, 12): the ray through it is close to the axis.
  const size_t centre = 12 * 40 + 20;
  EXPECT_NEAR(depth->pixels[centre], 2.0f, 0.01f);
  EXPECT_NEAR(normal->pixels[3 * centre + 2], -1.0f, 1e-6f);
  EXPECT_NEAR(albedo->pixels[3 * centre + 1], 0.4f, 1e-6f);
  EXPECT_EQ(beauty->pixels[4 * centre + 3], 1.0f);
  EXPECT_EQ(beauty->pixels[4 * centre], 0.0f);  // no lights
  // Corner pixel: a slant distance of 2 / cos(angle) > 2.
  EXPECT_GT(depth->pixels[0], 2.05f);
  std::map<std::string, std::string> meta(image.metadata.begin(), image.metadata.end());
  EXPECT_EQ(meta["method"], "path");
  EXPECT_EQ(meta["spp"], "2");
  EXPECT_EQ(meta["seed"], "7");
  EXPECT_EQ(meta["maxDepth"], "3");
  EXPECT_TRUE(meta.count("renderSeconds"));
}

TEST(PathIntegrator, AlbedoFollowsSpecularChains) {
  // A mirror of reflectance 0.5 reflects the camera's view onto a diffuse wall of albedo 0.8.
  SceneDescription description;
  Material mirror;
  mirror.kind = MaterialKind::Mirror;
  mirror.baseColor = Rgb(0.5f);
  addQuad(description, {-5, -5, 2}, {-5, 5, 2}, {5, 5, 2}, {5, -5, 2}, addMaterial(description, mirror), "mirror");
  addQuad(description, {-50, -50, -3}, {-50, 50, -3}, {50, 50, -3}, {50, -50, -3},
          addMaterial(description, diffuse(Rgb(0.8f))), "wall");
  const RenderScene scene(std::move(description));
  PathTracerSettings settings = smallSettings(1);
  const Camera camera = lookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 0.5f);
  const PathRenderResult result = renderPathTraced(scene, camera, settings, CancelToken{}, nullptr);
  const size_t centre = 12 * 40 + 20;
  EXPECT_NEAR(result.image.findLayer("albedo")->pixels[3 * centre], 0.4f, 1e-6f);
  EXPECT_NEAR(result.image.findLayer("Z")->pixels[centre], 2.0f, 0.01f);  // first hit: the mirror
}

TEST(PathIntegrator, TimeBudgetRendersWholePassesEqualToAFixedCount) {
  const RenderScene scene(test::cornellBoxWithoutBlocks(Rgb(17.0f, 12.0f, 4.0f), 0.7f));
  PathTracerSettings timed = smallSettings(0);
  timed.timeBudgetSeconds = 0.3;
  const PathRenderResult a = renderPathTraced(scene, kCornellCamera, timed, CancelToken{}, nullptr);
  ASSERT_GE(a.samplesPerPixel, 1);
  EXPECT_FALSE(a.interrupted);
  // Whatever count the clock allowed, the image equals the fixed-count render of that count.
  const PathRenderResult b = renderPathTraced(scene, kCornellCamera, smallSettings(a.samplesPerPixel), CancelToken{}, nullptr);
  EXPECT_EQ(a.image.findLayer("")->pixels, b.image.findLayer("")->pixels);
  std::map<std::string, std::string> meta(a.image.metadata.begin(), a.image.metadata.end());
  EXPECT_EQ(meta["spp"], std::to_string(a.samplesPerPixel));
  // With both budgets the sample count is an upper bound.
  PathTracerSettings both = smallSettings(3);
  both.timeBudgetSeconds = 100;
  EXPECT_EQ(renderPathTraced(scene, kCornellCamera, both, CancelToken{}, nullptr).samplesPerPixel, 3);
}

TEST(PathIntegrator, CancelledBeforeStartReturnsAnEmptyInterruptedImage) {
  const RenderScene scene(test::cornellBoxWithoutBlocks(Rgb(17.0f), 0.7f));
  CancelToken cancel;
  cancel.cancel();
  const PathRenderResult r = renderPathTraced(scene, kCornellCamera, smallSettings(4), cancel, nullptr);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.samplesPerPixel, 0);
  for (size_t i = 3; i < r.image.findLayer("")->pixels.size(); i += 4) ASSERT_EQ(r.image.findLayer("")->pixels[i], 0.0f);
}

TEST(PathIntegrator, CancelMidRenderKeepsFinishedTilesNormalised) {
  const RenderScene scene(test::cornellBoxWithoutBlocks(Rgb(17.0f, 12.0f, 4.0f), 0.7f));
  CancelToken cancel;
  std::atomic<int> calls{0};
  // Cancel after the first finished tile; the single-threaded arena makes the count exact.
  const ProgressCallback progress = [&](const ProgressUpdate& update) {
    EXPECT_EQ(update.stage, "path");
    EXPECT_GE(update.fraction, 0.0);
    EXPECT_LE(update.fraction, 1.0);
    if (++calls == 1) cancel.cancel();
  };
  tbb::task_arena arena(1);
  PathRenderResult partial;
  arena.execute([&] { partial = renderPathTraced(scene, kCornellCamera, smallSettings(4), cancel, progress); });
  EXPECT_TRUE(partial.interrupted);
  EXPECT_EQ(calls.load(), 1);
  // Renders proceed in passes starting at one sample per pixel: the tile finished before the
  // cancellation (the first 16 x 16 block of the first pass) equals a 1-spp render there; the
  // rest is empty.
  const PathRenderResult full = renderPathTraced(scene, kCornellCamera, smallSettings(1), CancelToken{}, nullptr);
  const std::vector<float>& p = partial.image.findLayer("")->pixels;
  const std::vector<float>& f = full.image.findLayer("")->pixels;
  size_t rendered = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 40; ++x) {
      const size_t i = 4 * (size_t(y) * 40 + size_t(x));
      if (p[i + 3] == 1.0f) {
        ++rendered;
        EXPECT_EQ(p[i], f[i]);
      } else {
        EXPECT_EQ(p[i], 0.0f);
      }
    }
  EXPECT_EQ(rendered, 256u);
}

TEST(PathIntegrator, RejectsInvalidSettings) {
  const RenderScene scene(test::cornellBoxWithoutBlocks(Rgb(17.0f), 0.7f));
  PathTracerSettings s = smallSettings(4);
  s.width = 0;
  EXPECT_THROW(renderPathTraced(scene, kCornellCamera, s, CancelToken{}, nullptr), InputError);
  s = smallSettings(0);
  EXPECT_THROW(renderPathTraced(scene, kCornellCamera, s, CancelToken{}, nullptr), InputError);
  s = smallSettings(4);
  s.maxDepth = -1;
  EXPECT_THROW(renderPathTraced(scene, kCornellCamera, s, CancelToken{}, nullptr), InputError);
  Camera bad = kCornellCamera;
  bad.yfov = 0;
  EXPECT_THROW(renderPathTraced(scene, bad, smallSettings(1), CancelToken{}, nullptr), InputError);
}

}  // namespace
}  // namespace twopass
