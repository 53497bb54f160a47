// The one render loop every camera image goes through (path tracer, final and guided gather,
// the first-pass image): 16 x 16 tiles in parallel with TBB, in passes over the whole image
// that start at one sample per pixel and grow geometrically, so an interrupted render is a
// complete image at a lower sample count and a time budget runs a pass only if it is
// predicted to fit. It owns validation of the shared settings, cancellation, progress, the
// guard against non-finite samples, the layer sums and the common metadata; a method plugs in
// a PixelWorker that traces one sample of one pixel.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/cancel.h"
#include "core/math.h"
#include "core/progress.h"
#include "image/rendered_image.h"
#include "image/sample_accumulator.h"

namespace twopass {

// What every camera render shares. Each method's settings derive from it and set their own
// default sample count.
struct CameraRenderSettings {
  int width = 640, height = 480;
  // Samples per pixel; with a time budget the maximum (0 = as many as the time allows).
  int samplesPerPixel = 16;
  double timeBudgetSeconds = 0;  // 0 = none
  // Maximum number of scattering events along a camera path: 0 shows emitters only.
  int maxDepth = 64;
  uint64_t seed = 1;
};

// Throws InputError, naming `who` (e.g. "path tracer"), for a bad size, sample count, time
// budget or depth.
void validateCameraRenderSettings(const CameraRenderSettings& settings, const std::string& who);

// The most RGB layers a method writes besides the beauty (the gather's four, and a slot for
// light scattered in media, "volume", which the media issues add).
inline constexpr size_t kMaxFilmLayers = 5;

// What one sample of one pixel returns to the film.
struct FilmSample {
  Rgb radiance{0.0f};
  std::array<Rgb, kMaxFilmLayers> layers{};  // in the order of FilmLayout::averagedLayers
  Rgb firstSampleLayer{0.0f};                // FilmLayout::firstSampleLayer's value
  Vec3 normal{0.0f};  // first-hit shading normal (zero where nothing was hit)
  float depth = 0;    // first-hit distance
  bool hitSomething = false;
  uint32_t rays = 0;  // rays traced
};

// A method's own sample (radiance, normal, depth, hitSomething, rays) as a film sample with
// `layers` in the order of its FilmLayout.
template <typename MethodSample>
FilmSample toFilmSample(const MethodSample& own, std::initializer_list<Rgb> layers) {
  FilmSample sample;
  sample.radiance = own.radiance;
  std::copy(layers.begin(), layers.end(), sample.layers.begin());
  sample.normal = own.normal;
  sample.depth = own.depth;
  sample.hitSomething = own.hitSomething;
  sample.rays = own.rays;
  return sample;
}

// The layers of a method's image: "" (R, G, B, A), the averaged RGB layers, "N" (X, Y, Z),
// "Z", then the optional first-sample layer (a value that must not be averaged, such as a
// false colour per element).
struct FilmLayout {
  std::vector<std::string> averagedLayers;
  // The first `lightLayers` averaged layers hold parts of the beauty: a sample whose beauty
  // or any of them is not finite has them all dropped (and counted).
  size_t lightLayers = 0;
  std::string firstSampleLayer;  // empty: none
};

// The per-thread worker of a method: stateless, shared by every thread, and a pure function
// of (pixel, sample) and the seed it was made with, so images do not depend on the thread
// count or on how samples are split into passes. Methods derive final classes from it.
class PixelWorker {
 public:
  virtual ~PixelWorker() = default;
  virtual FilmSample trace(int x, int y, uint32_t sampleIndex) const = 0;
};

struct CameraRenderResult {
  RenderedImage image;
  int samplesPerPixel = 0;  // samples every pixel received (complete passes)
  double seconds = 0;       // wall clock from the method's start (its set-up included)
  bool interrupted = false;
  uint64_t raysTraced = 0;
  // Samples whose light came out NaN or infinite, dropped (counted as black); also in the
  // metadata as nonFiniteSamples when not zero.
  uint64_t nonFiniteSamples = 0;
};

// How a render is named and timed. The time budget counts from `start`, so the method's
// set-up (light tables, gather tables) is paid from it.
struct CameraRenderJob {
  std::string method;  // metadata "method" and the progress detail
  std::string stage;   // progress stage, e.g. "path", "pass2"
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  // Appended to the common metadata (method, spp, seed, renderSeconds, maxDepth, rays).
  std::vector<std::pair<std::string, std::string>> metadata;
};

struct PixelTile {
  int x0, y0, x1, y1;
};

// Renders samples [firstSample, endSample) of every pixel of a tile into the film, adding the
// rays traced and the non-finite samples dropped.
using TileRenderer = std::function<void(const PixelTile& tile, uint32_t firstSample, uint32_t endSample,
                                        SampleAccumulator& film, uint64_t& rays, uint64_t& nonFinite)>;

// The loop itself: tiles and passes, budget, cancellation, progress, resolve and metadata.
CameraRenderResult renderCameraTiles(const CameraRenderSettings& settings, const FilmLayout& layout,
                                     const CameraRenderJob& job, const CancelToken& cancel,
                                     const ProgressCallback& progress, const TileRenderer& renderTile);

namespace camera_render_detail {

// Samples [first, end) of pixel p with kLayers averaged layers: the additions of
// SampleAccumulator::add, in sample order, on the pixel's sums held in locals while its
// samples run, so the split into passes never changes a pixel.
template <size_t kLayers, typename Worker>
void renderPixel(const Worker& worker, int x, int y, size_t p, uint32_t first, uint32_t end, size_t lightLayers,
                 SampleAccumulator& film, uint64_t& rays, uint64_t& nonFinite) {
  constexpr size_t kSums = 3 * (kLayers + 2);  // beauty, the layers, the normal
  double* slot = film.sumsOf(p);
  std::array<double, kSums> sums;
  std::copy_n(slot, kSums, sums.begin());
  double depth = film.depthSumOf(p);
  uint32_t hits = film.depthCountOf(p);
  for (uint32_t s = first; s < end; ++s) {
    FilmSample sample = worker.trace(x, y, s);
    rays += sample.rays;
    // One NaN would poison the pixel for good: drop the sample's light, but count it
    // (reported in the metadata) so a numerical bug cannot hide.
    bool finite = isFinite(sample.radiance);
    for (size_t l = 0; l < lightLayers; ++l) finite = finite && isFinite(sample.layers[l]);
    if (!finite) {
      sample.radiance = Rgb(0.0f);
      for (size_t l = 0; l < lightLayers; ++l) sample.layers[l] = Rgb(0.0f);
      ++nonFinite;
    }
    for (int c = 0; c < 3; ++c) {
      sums[size_t(c)] += sample.radiance[c];
      for (size_t l = 0; l < kLayers; ++l) sums[3 * (l + 1) + size_t(c)] += sample.layers[l][c];
      sums[3 * (kLayers + 1) + size_t(c)] += sample.normal[c];
    }
    if (sample.hitSomething) {
      depth += sample.depth;
      ++hits;
    }
    if (s == 0) film.setFirstSampleValue(p, sample.firstSampleLayer);
  }
  std::copy_n(sums.begin(), kSums, slot);
  film.depthSumOf(p) = depth;
  film.depthCountOf(p) = hits;
  film.setSampleCount(p, end);
}

template <size_t kLayers, typename Worker>
TileRenderer tileRenderer(const Worker& worker, size_t lightLayers, int width) {
  return [&worker, lightLayers, width](const PixelTile& tile, uint32_t first, uint32_t end, SampleAccumulator& film,
                                       uint64_t& rays, uint64_t& nonFinite) {
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x)
        renderPixel<kLayers>(worker, x, y, size_t(y) * size_t(width) + size_t(x), first, end, lightLayers, film,
                             rays, nonFinite);
  };
}

}  // namespace camera_render_detail

// Renders samples [0, spp) of every pixel with `worker` (a PixelWorker, best a final class:
// its trace is then called directly, inlined into the per-sample loop, which is compiled for
// the layout's number of layers). Bit-identical for any thread count. On cancellation
// (polled per tile) the partial image: every pixel divided by its own sample count (pixels
// without samples are 0 with A = 0), with interrupted = true.
template <typename Worker>
CameraRenderResult renderCameraImage(const CameraRenderSettings& settings, const FilmLayout& layout,
                                     const Worker& worker, const CameraRenderJob& job, const CancelToken& cancel,
                                     const ProgressCallback& progress) {
  using namespace camera_render_detail;
  const size_t light = layout.lightLayers;
  const int w = settings.width;
  TileRenderer renderTile;
  switch (layout.averagedLayers.size()) {
    case 0: renderTile = tileRenderer<0>(worker, light, w); break;
    case 1: renderTile = tileRenderer<1>(worker, light, w); break;
    case 2: renderTile = tileRenderer<2>(worker, light, w); break;
    case 3: renderTile = tileRenderer<3>(worker, light, w); break;
    case 4: renderTile = tileRenderer<4>(worker, light, w); break;
    case 5: renderTile = tileRenderer<5>(worker, light, w); break;
    default: break;  // renderCameraTiles refuses the layout
  }
  return renderCameraTiles(settings, layout, job, cancel, progress, renderTile);
}

}  // namespace twopass
