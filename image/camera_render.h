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
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "core/cancel.h"
#include "core/math.h"
#include "core/progress.h"
#include "image/rendered_image.h"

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
// count or on how samples are split into passes.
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

// Renders samples [0, spp) of every pixel with `worker`. Bit-identical for any thread count.
// On cancellation (polled per tile) the partial image: every pixel divided by its own sample
// count (pixels without samples are 0 with A = 0), with interrupted = true.
CameraRenderResult renderCameraImage(const CameraRenderSettings& settings, const FilmLayout& layout,
                                     const PixelWorker& worker, const CameraRenderJob& job,
                                     const CancelToken& cancel, const ProgressCallback& progress);

}  // namespace twopass
