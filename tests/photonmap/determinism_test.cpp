// The maps and the image do not depend on the thread count: photons are traced in fixed
// chunks, stored in photon order, and every random number comes from (seed, map, photon).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>

#include "core/error.h"

#include "photonmap_test_scenes.h"

namespace twopass {
namespace {

using namespace photontest;

bool samePhotons(const PhotonMap& a, const PhotonMap& b) {
  return a.size() == b.size() &&
         (a.size() == 0 || std::memcmp(a.photons().data(), b.photons().data(), a.size() * sizeof(Photon)) == 0);
}

TEST(PhotonMapDeterminism, MapsAndImageAreIdenticalWithOneAndTwoThreads) {
  const RenderScene scene(libraryScene("scenes/stress/caustic/caustic.gltf"));
  const LightSampler lights(scene);
  PhotonMapSettings settings;
  settings.globalPhotons = 40000;  // more than one batch of photons
  settings.causticPhotons = 100;  // the cap, 40 x 100 emitted, holds about 40
  const auto run = [&](int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    PhotonMaps maps = tracePhotonMaps(scene, lights, settings);
    RenderedImage image = renderPhotonMap(scene, lights, maps, scene.description().cameras.at(1),
                                          smallImage(16, 12, 2), CancelToken{}, {})
                              .image;
    return std::make_pair(std::move(maps), std::move(image));
  };
  const auto [oneMaps, oneImage] = run(1);
  const auto [twoMaps, twoImage] = run(2);
  EXPECT_GE(oneMaps.global.size(), settings.globalPhotons);
  EXPECT_GT(oneMaps.caustic.size(), 10u);
  EXPECT_EQ(oneMaps.statistics.globalEmitted, twoMaps.statistics.globalEmitted);
  EXPECT_EQ(oneMaps.statistics.causticEmitted, twoMaps.statistics.causticEmitted);
  EXPECT_TRUE(samePhotons(oneMaps.global, twoMaps.global));
  EXPECT_TRUE(samePhotons(oneMaps.caustic, twoMaps.caustic));
  ASSERT_EQ(oneImage.layers.size(), twoImage.layers.size());
  for (size_t l = 0; l < oneImage.layers.size(); ++l) EXPECT_EQ(oneImage.layers[l].pixels, twoImage.layers[l].pixels);
}

TEST(PhotonMapDeterminism, BadSettingsAreRefusedNamingThem) {
  PhotonMapSettings settings;
  settings.neighbours = 0;
  EXPECT_THROW(validatePhotonMapSettings(settings), InputError);
  settings = {};
  settings.maxRadius = -1;
  EXPECT_THROW(validatePhotonMapSettings(settings), InputError);
  PhotonMapImageSettings image;
  image.gatherRays = 0;
  EXPECT_THROW(validatePhotonMapImageSettings(image), InputError);
}

}  // namespace
}  // namespace twopass
