// The caustic stress scene (scenes/stress/caustic): light through the glass sphere focuses
// in a small spot on the floor under the sphere's side away from the light, centred near
// (1.62, 0, 1.50). The caustic map must show it: seen from camera `above`'s position through
// a narrow view onto the spot (10 cm across, through the glass for part of it), the mean and
// the concentration of the light against the path tracer's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "path_tracer/path_integrator.h"
#include "photonmap_test_scenes.h"

namespace twopass {
namespace {

using namespace photontest;

constexpr int kSize = 16;
const Vec3 kSpot{1.62f, 0.0f, 1.50f};

Camera spotCamera(const RenderScene& scene) {
  Camera camera = scene.description().cameras.at(1);  // `above`
  camera.forward = normalize(kSpot - camera.position);
  camera.up = normalize(cross(cross(camera.forward, Vec3{0, 1, 0}), camera.forward));
  camera.yfov = 2 * std::atan(0.05f / length(kSpot - camera.position));  // 10 cm at the spot
  camera.aspectRatio = 1;
  return camera;
}

// The mean (R) of the whole view, and of its central 4 x 4 pixels over that of the outer ring of 2 pixels.
struct SpotMeasure {
  double mean = 0, concentration = 0;
};
SpotMeasure measure(const RenderedImage& image) {
  const double centre = regionMean(image, 6, 6, 10, 10);
  const double all = regionMean(image, 0, 0, kSize, kSize), inner = regionMean(image, 2, 2, kSize - 2, kSize - 2);
  const double ring = (all * kSize * kSize - inner * (kSize - 4) * (kSize - 4)) / (kSize * kSize - (kSize - 4) * (kSize - 4));
  return {all, centre / ring};
}

// The path tracer's, cached from DISABLED_PathTracedReference below (32768 spp; seeds 5 and
// 6 gave 3.0574 and 3.0565, concentration 81.2 and 84.9; 35 s on 2 cores).
constexpr double kPathMean = 3.057, kPathConcentration = 83.1;

TEST(PhotonMapCaustic, DISABLED_PathTracedReference) {
  const RenderScene scene(libraryScene("scenes/stress/caustic/caustic.gltf"));
  for (const uint64_t seed : {5, 6}) {
    PathTracerSettings settings;
    settings.width = settings.height = kSize;
    settings.samplesPerPixel = 32768;
    settings.seed = seed;
    const SpotMeasure m = measure(renderPathTraced(scene, spotCamera(scene), settings, CancelToken{}, {}).image);
    std::printf("path seed %llu: mean %.4f, concentration %.3f\n", (unsigned long long)seed, m.mean, m.concentration);
  }
}

TEST(PhotonMapCaustic, TheFocusedSpotMatchesThePathTracer) {
  const RenderScene scene(libraryScene("scenes/stress/caustic/caustic.gltf"));
  const LightSampler lights(scene);
  PhotonMapSettings settings;
  settings.globalPhotons = 20000;
  settings.causticPhotons = 5000;
  const PhotonMaps maps = tracePhotonMaps(scene, lights, settings);
  EXPECT_TRUE(maps.statistics.hasSpecular);
  // About 1% of the flux reaches the floor through the sphere (the scene's README): the
  // emission cap (40 x 5000) is reached first.
  const double reaching = double(maps.caustic.size()) / double(maps.statistics.causticEmitted);
  EXPECT_NEAR(reaching, 0.01, 0.002);
  const SpotMeasure m =
      measure(renderPhotonMap(scene, lights, maps, spotCamera(scene), smallImage(kSize, kSize, 64), CancelToken{}, {})
                  .image);
  std::printf("photon map: mean %.4f (path %.4f), concentration %.3f (path %.3f)\n", m.mean, kPathMean,
              m.concentration, kPathConcentration);
  // Measured (20 neighbours): +0.8%, and 0.93 of the concentration (the estimate's disks,
  // 2-3 mm in the spot, spread its edge a little); 50 neighbours gave +4% and 0.87.
  EXPECT_NEAR(m.mean / kPathMean, 1.0, 0.1);
  EXPECT_NEAR(m.concentration / kPathConcentration, 1.0, 0.25);
}

}  // namespace
}  // namespace twopass
