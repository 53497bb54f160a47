#include "path_tracer/path_integrator.h"


#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/flush_to_zero.h"
#include "core/progressive_tiles.h"
#include "image/sample_accumulator.h"
#include "path_tracer/path_tracer.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {

namespace {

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

void renderTile(const PathTracer& tracer, const PixelTile& tile, int width, uint32_t firstSample, uint32_t endSample,
                SampleAccumulator& acc, uint64_t& rays, uint64_t& nonFinite) {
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
        const Rgb layers[] = {sample.albedo};
        acc.add(p, sample.radiance, layers, sample.normal, sample.hitSomething, sample.depth);
      }
      acc.setSampleCount(p, endSample);
    }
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

  SampleAccumulator acc(settings.width, settings.height, {"albedo"});
  ProgressiveBudget budget;
  budget.width = settings.width;
  budget.height = settings.height;
  budget.samplesPerPixel = settings.samplesPerPixel;
  budget.timeBudgetSeconds = settings.timeBudgetSeconds;
  budget.secondsAlreadyUsed = elapsed();
  const ProgressiveOutcome outcome = renderProgressively(
      budget, cancel, progress, "path", "",
      [&](const PixelTile& tile, uint32_t first, uint32_t end, uint64_t& rays, uint64_t& nonFinite) {
        renderTile(tracer, tile, settings.width, first, end, acc, rays, nonFinite);
      });

  PathRenderResult result;
  result.image = acc.resolve();
  result.samplesPerPixel = int(outcome.samplesPerPixel);
  result.seconds = elapsed();
  result.interrupted = outcome.interrupted;
  result.raysTraced = outcome.rays;
  result.nonFiniteSamples = outcome.nonFiniteSamples;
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
