// The photon map in the white furnace (REFERENCES.md): every surface emits Le = 1 and
// reflects rho = 0.5, so every pixel shows Le / (1 - rho) = 2. Emission, next-event
// estimation and the final gather into the global map must add up to it without double
// counting; what is left is the density estimate's bias (its disks reach past the edges of
// the room's faces, where they hold fewer photons than their area says).
#include <gtest/gtest.h>

#include <cstdio>

#include "photonmap_test_scenes.h"

namespace twopass {
namespace {

using namespace photontest;

TEST(PhotonMapFurnace, EveryPixelShowsLeOverOneMinusRhoWithinTheEstimatesBias) {
  const RenderScene scene(libraryScene("scenes/furnace/furnace-0.5.gltf"));
  const LightSampler lights(scene);
  PhotonMapSettings settings;
  settings.globalPhotons = 20000;
  const PhotonMaps maps = tracePhotonMaps(scene, lights, settings);
  EXPECT_EQ(maps.caustic.size(), 0u);  // no mirror or glass
  EXPECT_FALSE(maps.statistics.hasSpecular);
  // Mean path length 1 / (1 - rho) = 2 diffuse hits per photon.
  EXPECT_NEAR(double(maps.global.size()) / double(maps.statistics.globalEmitted), 2.0, 0.05);
  // The map's total flux: emitted pi x area, times 1 + rho + rho^2 ... = 2 (every hit stored).
  double flux = 0;
  for (const Photon& p : maps.global.photons()) flux += p.power.x;
  const double area = 2 * (4 * 2.5 + 4 * 3 + 2.5 * 3) + 6 * 0.8 * 0.8;
  EXPECT_NEAR(flux / (kPi * area * 2.0), 1.0, 0.03);  // roulette noise 0.7%
  const RenderedImage image =
      renderPhotonMap(scene, lights, maps, scene.description().cameras.at(0), smallImage(24, 16, 4), CancelToken{}, {})
          .image;
  double mean = 0;
  for (int c = 0; c < 3; ++c) mean += regionMean(image, 0, 0, 24, 16, c) / 3;
  std::printf("furnace 0.5: image mean %.4f (exact 2)\n", mean);
  // Measured +0.37% at these counts (seed 1, 20 neighbours; 50: +0.16%); the bound allows for the estimate's bias at the
  // room's edges and corners, where disks cut by an edge hold fewer photons than their area
  // says, 2.5%, the noise of 1536 samples being 0.3%.
  EXPECT_NEAR(mean, 2.0, 0.05);
}

}  // namespace
}  // namespace twopass
