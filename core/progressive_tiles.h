// The per-pixel render loop every image method shares: 16 x 16 tiles in parallel with TBB,
// in passes over the whole image that start at one sample per pixel and grow geometrically
// up to kMaxPassSamples. An interrupted render is therefore a complete image at a lower
// sample count, cancellation is noticed within one tile of one pass, and under a time budget
// a pass runs only if it is predicted to fit. The method's renderTile must sum samples per
// pixel in index order, so the split into passes never changes the image.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cancel.h"
#include "core/flush_to_zero.h"
#include "core/progress.h"

namespace twopass {

struct PixelTile {
  int x0, y0, x1, y1;
};

struct ProgressiveBudget {
  int width = 0, height = 0;
  int samplesPerPixel = 0;       // 0: as many as the time allows
  double timeBudgetSeconds = 0;  // 0: none
  double secondsAlreadyUsed = 0;  // the caller's set-up, counted against the budget
};

struct ProgressiveOutcome {
  uint32_t samplesPerPixel = 0;  // complete passes (tiles of an interrupted pass may have more)
  bool interrupted = false;
  uint64_t rays = 0;
  uint64_t nonFiniteSamples = 0;
};

// renderTile(const PixelTile&, uint32_t firstSample, uint32_t endSample, uint64_t& rays,
// uint64_t& nonFiniteSamples) renders samples [firstSample, endSample) of every pixel of a tile.
template <typename RenderTile>
ProgressiveOutcome renderProgressively(const ProgressiveBudget& budget, const CancelToken& cancel,
                                       const ProgressCallback& progress, const std::string& stage,
                                       const std::string& detailPrefix, RenderTile&& renderTile) {
  constexpr int kTileSize = 16;
  constexpr uint32_t kMaxPassSamples = 64;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  std::vector<PixelTile> tiles;
  for (int y = 0; y < budget.height; y += kTileSize)
    for (int x = 0; x < budget.width; x += kTileSize)
      tiles.push_back({x, y, std::min(x + kTileSize, budget.width), std::min(y + kTileSize, budget.height)});

  ScopedFlushToZero callerFlush;
  FlushToZeroObserver workerFlush;
  const bool timed = budget.timeBudgetSeconds > 0;
  const uint32_t maxSamples = budget.samplesPerPixel > 0 ? uint32_t(budget.samplesPerPixel) : UINT32_MAX;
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
        renderTile(tiles[t], first, end, tileRays, tileNonFinite);
        rays.fetch_add(tileRays, std::memory_order_relaxed);
        nonFinite.fetch_add(tileNonFinite, std::memory_order_relaxed);
        const size_t done = tilesDone.fetch_add(1, std::memory_order_relaxed) + 1;
        if (progress) {
          const double passFraction = double(done) / double(tiles.size());
          double fraction = budget.samplesPerPixel > 0
                                ? (double(first) + passFraction * double(passSamples)) / double(maxSamples)
                                : 0.0;
          if (timed)
            fraction = std::max(fraction, (budget.secondsAlreadyUsed + elapsed()) / budget.timeBudgetSeconds);
          progress({stage, std::min(1.0, fraction),
                    detailPrefix + "spp " + std::to_string(first) + "+" + std::to_string(passSamples) + ", tile " +
                        std::to_string(done) + "/" + std::to_string(tiles.size())});
        }
      }
    });
    if (interrupted.load()) break;
    completed = end;
    uint32_t nextPass = std::min({maxSamples - completed, completed, kMaxPassSamples});
    if (timed) {
      const double own = elapsed();
      const double perSample = own / double(completed);
      const double left = budget.timeBudgetSeconds - budget.secondsAlreadyUsed - own;
      const double fits = perSample > 0 ? std::floor(left / perSample) : double(nextPass);
      nextPass = uint32_t(std::clamp(fits, 0.0, double(nextPass)));
    }
    passSamples = nextPass;
  }
  return {completed, interrupted.load(), rays.load(), nonFinite.load()};
}

}  // namespace twopass
