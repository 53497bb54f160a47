#include "path_tracer/path_integrator.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/flush_to_zero.h"
#include "path_tracer/path_tracer.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {

namespace {

constexpr int kTileSize = 16;

struct Tile {
  int x0, y0, x1, y1;
};

// Per-pixel sums in double, added in sample order, so a pixel's value does not depend on
// how the samples were split into passes or tiles.
struct Accumulator {
  std::vector<double> radiance, albedo, normal, depth;
  std::vector<uint32_t> samples, depthSamples;
  explicit Accumulator(size_t pixels)
      : radiance(3 * pixels), albedo(3 * pixels), normal(3 * pixels), depth(pixels), samples(pixels),
        depthSamples(pixels) {}
};

void validate(const PathTracerSettings& s) {
  if (s.width <= 0 || s.height <= 0)
    throw InputError("path tracer: resolution " + std::to_string(s.width) + " x " + std::to_string(s.height) +
                     " is not positive");
  if (s.samplesPerPixel < 0) throw InputError("path tracer: samples per pixel must not be negative");
  if (!(s.timeBudgetSeconds >= 0) || !std::isfinite(s.timeBudgetSeconds))
    throw InputError("path tracer: time budget must be a non-negative number of seconds");
  if (s.samplesPerPixel == 0 && s.timeBudgetSeconds == 0)
    throw InputError("path tracer: give a sample count or a time budget");
  if (s.maxDepth < 0) throw InputError("path tracer: maximum depth must not be negative");
}

void renderTile(const PathTracer& tracer, const Tile& tile, int width, uint32_t firstSample, uint32_t endSample,
                Accumulator& acc, uint64_t& rays, uint64_t& nonFinite) {
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const size_t p = size_t(y) * size_t(width) + size_t(x);
      for (uint32_t s = firstSample; s < endSample; ++s) {
        PathSample sample = tracer.trace(x, y, s);
        rays += sample.rays;
        // One NaN would poison the pixel for good: drop the sample's radiance, but count it
        // (reported in the metadata) so a numerical bug cannot hide.
        if (!isFinite(sample.radiance)) {
          sample.radiance = Rgb(0.0f);
          ++nonFinite;
        }
        for (int c = 0; c < 3; ++c) {
          acc.radiance[3 * p + c] += sample.radiance[c];
          acc.albedo[3 * p + c] += sample.albedo[c];
          acc.normal[3 * p + c] += sample.normal[c];
        }
        if (sample.hitSomething) {
          acc.depth[p] += sample.depth;
          acc.depthSamples[p] += 1;
        }
      }
      acc.samples[p] = endSample;
    }
}

RenderedImage resolve(const Accumulator& acc, const PathTracerSettings& settings) {
  const size_t pixels = size_t(settings.width) * size_t(settings.height);
  RenderedImage image;
  image.width = settings.width;
  image.height = settings.height;
  ImageLayer beauty{"", {"R", "G", "B", "A"}, std::vector<float>(4 * pixels)};
  ImageLayer albedo{"albedo", {"R", "G", "B"}, std::vector<float>(3 * pixels)};
  ImageLayer normal{"N", {"X", "Y", "Z"}, std::vector<float>(3 * pixels)};
  ImageLayer depth{"Z", {"Z"}, std::vector<float>(pixels)};
  for (size_t p = 0; p < pixels; ++p) {
    const double n = acc.samples[p];
    const double inv = n > 0 ? 1.0 / n : 0.0;
    for (int c = 0; c < 3; ++c) {
      beauty.pixels[4 * p + c] = float(acc.radiance[3 * p + c] * inv);
      albedo.pixels[3 * p + c] = float(acc.albedo[3 * p + c] * inv);
    }
    beauty.pixels[4 * p + 3] = n > 0 ? 1.0f : 0.0f;
    const double nx = acc.normal[3 * p], ny = acc.normal[3 * p + 1], nz = acc.normal[3 * p + 2];
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len > 0)
      for (int c = 0; c < 3; ++c) normal.pixels[3 * p + c] = float(acc.normal[3 * p + c] / len);
    depth.pixels[p] = acc.depthSamples[p] > 0 ? float(acc.depth[p] / acc.depthSamples[p]) : kInfinity;
  }
  image.layers = {std::move(beauty), std::move(albedo), std::move(normal), std::move(depth)};
  return image;
}

}  // namespace

PathRenderResult renderPathTraced(const RenderScene& scene, const Camera& camera, const PathTracerSettings& settings,
                                  const CancelToken& cancel, const ProgressCallback& progress) {
  validate(settings);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const LightSampler lights(scene);
  const PathTracer tracer(scene, lights, pinhole, settings);

  std::vector<Tile> tiles;
  for (int y = 0; y < settings.height; y += kTileSize)
    for (int x = 0; x < settings.width; x += kTileSize)
      tiles.push_back({x, y, std::min(x + kTileSize, settings.width), std::min(y + kTileSize, settings.height)});

  Accumulator acc(size_t(settings.width) * size_t(settings.height));
  ScopedFlushToZero callerFlush;
  FlushToZeroObserver workerFlush;

  const bool timed = settings.timeBudgetSeconds > 0;
  const uint32_t maxSamples = settings.samplesPerPixel > 0 ? uint32_t(settings.samplesPerPixel) : UINT32_MAX;
  std::atomic<uint64_t> rays{0};
  std::atomic<uint64_t> nonFiniteSamples{0};
  std::atomic<bool> interrupted{false};
  uint32_t completed = 0;
  // Passes over the whole image start at one sample per pixel and grow geometrically up to
  // kMaxPassSamples, so an interrupted render is a complete image at a lower sample count
  // and cancellation is noticed within one tile of one pass. Timed passes run only if they
  // are predicted to fit. Samples are summed per pixel in index order, so the split into
  // passes does not change the image.
  constexpr uint32_t kMaxPassSamples = 64;
  uint32_t passSamples = 1;

  while (completed < maxSamples && passSamples > 0) {
    const uint32_t first = completed, end = completed + passSamples;
    std::atomic<size_t> tilesDone{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
      enableFlushToZero();  // also covers threads that joined before the observer existed
      for (size_t t = range.begin(); t != range.end(); ++t) {
        if (cancel.cancelled()) {
          interrupted.store(true, std::memory_order_relaxed);
          return;
        }
        uint64_t tileRays = 0, tileNonFinite = 0;
        renderTile(tracer, tiles[t], settings.width, first, end, acc, tileRays, tileNonFinite);
        rays.fetch_add(tileRays, std::memory_order_relaxed);
        nonFiniteSamples.fetch_add(tileNonFinite, std::memory_order_relaxed);
        const size_t done = tilesDone.fetch_add(1, std::memory_order_relaxed) + 1;
        if (progress) {
          const double passFraction = double(done) / double(tiles.size());
          double fraction = settings.samplesPerPixel > 0
                                ? (double(first) + passFraction * double(passSamples)) / double(maxSamples)
                                : 0.0;
          if (timed) fraction = std::max(fraction, elapsed() / settings.timeBudgetSeconds);
          progress({"path", std::min(1.0, fraction),
                    "spp " + std::to_string(first) + "+" + std::to_string(passSamples) + ", tile " +
                        std::to_string(done) + "/" + std::to_string(tiles.size())});
        }
      }
    });
    if (interrupted.load()) break;
    completed = end;
    if (!timed) {
      passSamples = std::min({maxSamples - completed, completed, kMaxPassSamples});
      continue;
    }
    const double used = elapsed();
    const double perSample = used / double(completed);
    const double left = settings.timeBudgetSeconds - used;
    const double fits = perSample > 0 ? std::floor(left / perSample) : double(completed);
    passSamples = uint32_t(std::clamp(fits, 0.0, double(std::min({completed, maxSamples - completed, kMaxPassSamples}))));
  }

  PathRenderResult result;
  result.image = resolve(acc, settings);
  result.samplesPerPixel = int(completed);
  result.seconds = elapsed();
  result.interrupted = interrupted.load();
  result.raysTraced = rays.load();
  result.nonFiniteSamples = nonFiniteSamples.load();
  result.image.metadata = {{"method", "path"},
                           {"spp", std::to_string(result.samplesPerPixel)},
                           {"seed", std::to_string(settings.seed)},
                           {"renderSeconds", std::to_string(result.seconds)},
                           {"maxDepth", std::to_string(settings.maxDepth)},
                           {"rays", std::to_string(result.raysTraced)}};
  if (result.nonFiniteSamples > 0)
    result.image.metadata.emplace_back("nonFiniteSamples", std::to_string(result.nonFiniteSamples));
  return result;
}

}  // namespace twopass
