#include "image/camera_render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/error.h"
#include "core/flush_to_zero.h"

namespace twopass {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kTileSize = 16;
constexpr uint32_t kMaxPassSamples = 64;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::vector<PixelTile> tilesOf(int width, int height) {
  std::vector<PixelTile> tiles;
  for (int y = 0; y < height; y += kTileSize)
    for (int x = 0; x < width; x += kTileSize)
      tiles.push_back({x, y, std::min(x + kTileSize, width), std::min(y + kTileSize, height)});
  return tiles;
}

}  // namespace

void validateCameraRenderSettings(const CameraRenderSettings& s, const std::string& who) {
  if (s.width <= 0 || s.height <= 0)
    throw InputError(who + ": resolution " + std::to_string(s.width) + " x " + std::to_string(s.height) +
                     " is not positive");
  if (s.samplesPerPixel < 0) throw InputError(who + ": samples per pixel must not be negative");
  if (!(s.timeBudgetSeconds >= 0) || !std::isfinite(s.timeBudgetSeconds))
    throw InputError(who + ": time budget must be a non-negative number of seconds");
  if (s.samplesPerPixel == 0 && s.timeBudgetSeconds == 0)
    throw InputError(who + ": give a sample count or a time budget");
  if (s.maxDepth < 0) throw InputError(who + ": maximum depth must not be negative");
}

CameraRenderResult renderCameraTiles(const CameraRenderSettings& settings, const FilmLayout& layout,
                                     const CameraRenderJob& job, const CancelToken& cancel,
                                     const ProgressCallback& progress, const TileRenderer& renderTile) {
  if (layout.averagedLayers.size() > kMaxFilmLayers)
    throw InputError("camera render: more layers than a film sample holds");
  const auto loopStart = Clock::now();
  const double setupSeconds = std::chrono::duration<double>(loopStart - job.start).count();
  const std::vector<PixelTile> tiles = tilesOf(settings.width, settings.height);
  SampleAccumulator film(settings.width, settings.height, layout.averagedLayers, layout.firstSampleLayer);
  const std::string detailPrefix = job.stage == job.method ? "" : job.method + ", ";

  ScopedFlushToZero callerFlush;
  FlushToZeroObserver workerFlush;
  const bool timed = settings.timeBudgetSeconds > 0;
  const uint32_t maxSamples = settings.samplesPerPixel > 0 ? uint32_t(settings.samplesPerPixel) : UINT32_MAX;
  std::atomic<uint64_t> rays{0};
  std::atomic<uint64_t> nonFinite{0};
  std::atomic<bool> interrupted{false};
  uint32_t completed = 0;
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
        renderTile(tiles[t], first, end, film, tileRays, tileNonFinite);
        rays.fetch_add(tileRays, std::memory_order_relaxed);
        nonFinite.fetch_add(tileNonFinite, std::memory_order_relaxed);
        const size_t done = tilesDone.fetch_add(1, std::memory_order_relaxed) + 1;
        if (progress) {
          const double passFraction = double(done) / double(tiles.size());
          double fraction = settings.samplesPerPixel > 0
                                ? (double(first) + passFraction * double(passSamples)) / double(maxSamples)
                                : 0.0;
          if (timed) fraction = std::max(fraction, secondsSince(job.start) / settings.timeBudgetSeconds);
          progress({job.stage, std::min(1.0, fraction),
                    detailPrefix + "spp " + std::to_string(first) + "+" + std::to_string(passSamples) + ", tile " +
                        std::to_string(done) + "/" + std::to_string(tiles.size())});
        }
      }
    });
    if (interrupted.load()) break;
    completed = end;
    uint32_t nextPass = std::min({maxSamples - completed, completed, kMaxPassSamples});
    if (timed) {
      const double own = secondsSince(loopStart);
      const double perSample = own / double(completed);
      const double left = settings.timeBudgetSeconds - setupSeconds - own;
      const double fits = perSample > 0 ? std::floor(left / perSample) : double(nextPass);
      nextPass = uint32_t(std::clamp(fits, 0.0, double(nextPass)));
    }
    passSamples = nextPass;
  }

  CameraRenderResult result;
  result.image = film.resolve();
  result.samplesPerPixel = int(completed);
  result.seconds = secondsSince(job.start);
  result.interrupted = interrupted.load();
  result.raysTraced = rays.load();
  result.nonFiniteSamples = nonFinite.load();
  result.image.metadata = {{"method", job.method},
                           {"spp", std::to_string(result.samplesPerPixel)},
                           {"seed", std::to_string(settings.seed)},
                           {"renderSeconds", std::to_string(result.seconds)},
                           {"maxDepth", std::to_string(settings.maxDepth)},
                           {"rays", std::to_string(result.raysTraced)}};
  result.image.metadata.insert(result.image.metadata.end(), job.metadata.begin(), job.metadata.end());
  if (result.nonFiniteSamples > 0)
    result.image.metadata.emplace_back("nonFiniteSamples", std::to_string(result.nonFiniteSamples));
  return result;
}

}  // namespace twopass
