// The one camera render loop, with a synthetic worker whose every sample is known: pixel
// means in double, the first-sample layer, the non-finite guard, determinism across thread
// counts and pass splits, cancellation, validation and metadata.
#include "image/camera_render.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rng.h"

namespace twopass {
namespace {

constexpr int kWidth = 37, kHeight = 21;  // not multiples of the tile size

// Sample s of pixel (x, y): a value from (seed, pixel, s); every 13th sample of a pixel on
// an even row is NaN in its beauty, every 17th is infinite in its second light layer.
class KnownWorker final : public PixelWorker {
 public:
  explicit KnownWorker(uint64_t seed) : seed_(seed) {}
  FilmSample trace(int x, int y, uint32_t s) const override {
    const uint64_t pixel = uint64_t(y) * kWidth + uint64_t(x);
    RandomStream rng(seed_, pixel, s);
    FilmSample sample;
    sample.radiance = Rgb(rng.next1D(), rng.next1D(), rng.next1D());
    for (Rgb& layer : sample.layers) layer = Rgb(rng.next1D(), rng.next1D(), rng.next1D());
    sample.firstSampleLayer = Rgb(float(s + 1));
    sample.hitSomething = (x + s) % 3 != 0 && x != 0;  // column 0 never hits
    sample.normal = sample.hitSomething ? Vec3(0.0f, 0.0f, 2.0f) : Vec3(0.0f);
    sample.depth = float(s);
    sample.rays = 2;
    if (y % 2 == 0 && s % 13 == 12) sample.radiance.x = std::numeric_limits<float>::quiet_NaN();
    if (s % 17 == 16) sample.layers[1].y = std::numeric_limits<float>::infinity();
    return sample;
  }
  static bool dropped(int y, uint32_t s) { return (y % 2 == 0 && s % 13 == 12) || s % 17 == 16; }

 private:
  uint64_t seed_;
};

const FilmLayout kLayout{{"direct", "indirect", "albedo"}, 2, "elements"};

CameraRenderSettings settingsWith(int spp, double seconds = 0) {
  CameraRenderSettings s;
  s.width = kWidth;
  s.height = kHeight;
  s.samplesPerPixel = spp;
  s.timeBudgetSeconds = seconds;
  s.seed = 5;
  return s;
}

CameraRenderResult render(const CameraRenderSettings& settings, int threads = 2, const CancelToken& cancel = {}) {
  const KnownWorker worker(settings.seed);
  CameraRenderResult result;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    result = renderCameraImage(settings, kLayout, worker, {"test", "test", {}, {{"extra", "1"}}}, cancel, {});
  });
  return result;
}

TEST(CameraRender, PixelsAreTheMeansOfTheirSamplesInDouble) {
  constexpr int kSpp = 40;  // passes 1, 1, 2, 4, 8, 16, 8
  const CameraRenderResult result = render(settingsWith(kSpp));
  ASSERT_EQ(result.samplesPerPixel, kSpp);
  ASSERT_EQ(result.image.layers.size(), 7u);  // "", direct, indirect, albedo, N, Z, elements
  const char* names[] = {"", "direct", "indirect", "albedo", "N", "Z", "elements"};
  for (size_t l = 0; l < 7; ++l) EXPECT_EQ(result.image.layers[l].name, names[l]);
  const KnownWorker worker(5);
  uint64_t dropped = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      double beauty[3] = {}, layers[3][3] = {}, depth = 0;
      int hits = 0;
      for (uint32_t s = 0; s < kSpp; ++s) {
        const FilmSample sample = worker.trace(x, y, s);
        const bool drop = KnownWorker::dropped(y, s);
        dropped += drop;
        for (int c = 0; c < 3; ++c) {
          if (!drop) beauty[c] += sample.radiance[c];
          for (int l = 0; l < 3; ++l)
            if (l >= 2 || !drop) layers[l][c] += sample.layers[size_t(l)][c];  // albedo is not light
        }
        if (sample.hitSomething) depth += sample.depth, ++hits;
      }
      const size_t p = size_t(y) * kWidth + size_t(x);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(result.image.layers[0].pixels[4 * p + size_t(c)], float(beauty[c] * (1.0 / kSpp)));
        for (int l = 0; l < 3; ++l)
          EXPECT_EQ(result.image.layers[size_t(l) + 1].pixels[3 * p + size_t(c)], float(layers[l][c] * (1.0 / kSpp)));
        EXPECT_EQ(result.image.layers[6].pixels[3 * p + size_t(c)], 1.0f);  // sample 0's value
      }
      EXPECT_EQ(result.image.layers[0].pixels[4 * p + 3], 1.0f);
      EXPECT_EQ(result.image.layers[4].pixels[3 * p + 2], hits ? 1.0f : 0.0f);  // unit normal
      EXPECT_EQ(result.image.layers[5].pixels[p], hits ? float(depth / hits) : std::numeric_limits<float>::infinity());
    }
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(result.nonFiniteSamples, dropped);
  EXPECT_EQ(result.raysTraced, uint64_t(2) * kWidth * kHeight * kSpp);
}

TEST(CameraRender, IsTheSameForAnyThreadCountAndPassSplit) {
  const CameraRenderResult one = render(settingsWith(24), 1);
  const CameraRenderResult two = render(settingsWith(24), 2);
  for (size_t l = 0; l < one.image.layers.size(); ++l)
    EXPECT_EQ(one.image.layers[l].pixels, two.image.layers[l].pixels) << one.image.layers[l].name;
  // A time budget splits the samples into other passes: the image is that of its count.
  const CameraRenderResult timed = render(settingsWith(0, 0.05));
  ASSERT_GE(timed.samplesPerPixel, 1);
  const CameraRenderResult fixed = render(settingsWith(timed.samplesPerPixel));
  EXPECT_EQ(timed.image.layers[0].pixels, fixed.image.layers[0].pixels);
}

TEST(CameraRender, ACancelledRenderReturnsAnEmptyImageMarkedInterrupted) {
  CancelToken cancel;
  cancel.cancel();
  const CameraRenderResult result = render(settingsWith(8), 2, cancel);
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(result.samplesPerPixel, 0);
  ASSERT_EQ(result.image.width, kWidth);
  for (size_t p = 0; p < size_t(kWidth) * kHeight; ++p) EXPECT_EQ(result.image.layers[0].pixels[4 * p + 3], 0.0f);
}

TEST(CameraRender, MetadataHasTheCommonKeysThenTheMethodsThenTheDroppedSamples) {
  const CameraRenderResult result = render(settingsWith(13));
  const auto& m = result.image.metadata;
  ASSERT_GE(m.size(), 8u);
  const char* keys[] = {"method", "spp", "seed", "renderSeconds", "maxDepth", "rays", "extra", "nonFiniteSamples"};
  for (size_t k = 0; k < 8; ++k) EXPECT_EQ(m[k].first, keys[k]);
  EXPECT_EQ(m[0].second, "test");
  EXPECT_EQ(m[1].second, "13");
  EXPECT_EQ(m[7].second, std::to_string(result.nonFiniteSamples));
}

TEST(CameraRender, RefusesBadSettingsNamingTheMethod) {
  CameraRenderSettings s = settingsWith(4);
  s.width = 0;
  try {
    validateCameraRenderSettings(s, "path tracer");
    FAIL() << "accepted a zero width";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("path tracer: resolution 0 x 21"), std::string::npos) << e.what();
  }
  s = settingsWith(0);
  EXPECT_THROW(validateCameraRenderSettings(s, "x"), InputError);  // neither samples nor time
  s = settingsWith(4, std::nan(""));
  EXPECT_THROW(validateCameraRenderSettings(s, "x"), InputError);
  s = settingsWith(4);
  s.maxDepth = -1;
  EXPECT_THROW(validateCameraRenderSettings(s, "x"), InputError);
}

}  // namespace
}  // namespace twopass
