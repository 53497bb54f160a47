// Photon tracing's stopping rules: the emission cap, cancellation, the time budget, and the
// progress it reports.
#include <gtest/gtest.h>

#include <string>

#include "photonmap_test_scenes.h"
#include "scene/scene_builder.h"

namespace twopass {
namespace {

using namespace photontest;

TEST(PhotonTracer, LightThatEscapesEndsAtTheEmissionCap) {
  // One emitting quad facing up, nothing above it: every photon escapes.
  SceneDescription description;
  Material lamp;
  lamp.emission = Rgb(1.0f);
  const uint32_t m = addMaterial(description, lamp);
  addQuad(description, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, m);
  const RenderScene scene(std::move(description));
  const LightSampler lights(scene);
  PhotonMapSettings settings;
  settings.globalPhotons = 50;
  const PhotonMaps maps = tracePhotonMaps(scene, lights, settings);
  EXPECT_EQ(maps.global.size(), 0u);
  EXPECT_EQ(maps.statistics.globalEmitted, 50 * PhotonMapSettings::kGlobalEmissionFactor);
}

TEST(PhotonTracer, CancelledBeforeTheFirstBatchTracesNothingAndSaysSo) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  const LightSampler lights(scene);
  CancelToken cancel;
  cancel.cancel();
  const PhotonMaps maps = tracePhotonMaps(scene, lights, PhotonMapSettings{}, {}, &cancel);
  EXPECT_TRUE(maps.statistics.interrupted);
  EXPECT_EQ(maps.global.size(), 0u);
  EXPECT_EQ(maps.statistics.globalEmitted, 0u);
}

TEST(PhotonTracer, ReportsProgressPerBatchAndATimeBudgetStopsBeforeTheCount) {
  const RenderScene scene(libraryScene("scenes/cornell-box/cornell-box.gltf"));
  const LightSampler lights(scene);
  PhotonMapSettings settings;
  settings.globalPhotons = 100000;
  int updates = 0;
  double last = 0;
  const PhotonMaps maps = tracePhotonMaps(scene, lights, settings, [&](const ProgressUpdate& u) {
    EXPECT_EQ(u.stage, "photons");
    EXPECT_GE(u.fraction, last);
    last = u.fraction;
    ++updates;
  });
  EXPECT_GE(maps.global.size(), settings.globalPhotons);
  EXPECT_GE(updates, 2);  // 100,000 stored of about 57,000 emitted: two batches
  EXPECT_EQ(last, 1.0);
  // A budget far shorter than one batch: at most one batch runs (the clock is read before
  // each), then it stops with what it has, not interrupted.
  settings.globalPhotons = 1u << 30;
  settings.timeBudgetSeconds = 1e-6;
  const PhotonMaps timed = tracePhotonMaps(scene, lights, settings);
  EXPECT_FALSE(timed.statistics.interrupted);
  EXPECT_LE(timed.statistics.globalEmitted, 32768u);
}

}  // namespace
}  // namespace twopass
