#include "pass2_gather/gather_integrator.h"


#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/flush_to_zero.h"
#include "core/progressive_tiles.h"
#include "image/sample_accumulator.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/gather_tracer.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {

namespace {

void validate(const Pass2Settings& s) {
  if (s.width <= 0 || s.height <= 0)
    throw InputError("pass 2: resolution " + std::to_string(s.width) + " x " + std::to_string(s.height) +
                     " is not positive");
  if (s.samplesPerPixel < 0) throw InputError("pass 2: samples per pixel must not be negative");
  if (!(s.timeBudgetSeconds >= 0) || !std::isfinite(s.timeBudgetSeconds))
    throw InputError("pass 2: time budget must be a non-negative number of seconds");
  if (s.samplesPerPixel == 0 && s.timeBudgetSeconds == 0)
    throw InputError("pass 2: give a sample count or a time budget");
  if (s.maxDepth < 0) throw InputError("pass 2: maximum depth must not be negative");
  if (!(s.alpha > 0.0f && s.alpha <= 1.0f))
    throw InputError("pass 2: alpha (BSDF share of the gather) must be in (0, 1]: without BSDF sampling light "
                     "that pass 1 missed would be lost");
  if (!(s.shortRayFactor >= 0.0f) || !std::isfinite(s.shortRayFactor))
    throw InputError("pass 2: the short-ray factor must be a non-negative number");
  if (!(s.causticStandInMaxShare >= 0.0f))
    throw InputError("pass 2: the caustic stand-in's share of the irradiance must be a non-negative number");
  if (!(s.linkStandInSolidAngle >= 0.0f) || !(s.linkStandInSolidAngle <= 4.0f * kPi))
    throw InputError("pass 2: the link stand-in solid angle must be in [0, 4 pi] steradians");
}

void renderTile(const GatherTracer& tracer, const PixelTile& tile, int width, uint32_t firstSample, uint32_t endSample,
                SampleAccumulator& acc, uint64_t& rays, uint64_t& nonFinite) {
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const size_t p = size_t(y) * size_t(width) + size_t(x);
      for (uint32_t s = firstSample; s < endSample; ++s) {
        GatherSample g = tracer.trace(x, y, s);
        rays += g.rays;
        // One NaN would poison the pixel for good: drop the sample's light, but count it
        // (reported in the metadata) so a numerical bug cannot hide.
        if (!isFinite(g.radiance) || !isFinite(g.direct) || !isFinite(g.indirect)) {
          g.radiance = g.direct = g.indirect = Rgb(0.0f);
          ++nonFinite;
        }
        const Rgb layers[] = {g.direct, g.indirect, g.firstPass, g.albedo};
        acc.add(p, g.radiance, layers, g.normal, g.hitSomething, g.depth);
      }
      acc.setSampleCount(p, endSample);
    }
}

}  // namespace

GatherMixture buildGatherTables(const Pass1Solution& solution, const Pass2Settings& settings) {
  ScopedFlushToZero flush;
  GatherMixture mixture(solution);
  if (settings.mode == GatherMode::Final && settings.smoothGather) mixture.buildCornerValues();
  return mixture;
}

Pass2RenderResult renderFinalGather(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress) {
  validate(settings);
  const auto start = std::chrono::steady_clock::now();
  const GatherMixture mixture = buildGatherTables(solution, settings);
  // Building the tables counts against the time budget: the render gets what is left.
  Pass2Settings remaining = settings;
  if (settings.timeBudgetSeconds > 0) {
    const double built = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    remaining.timeBudgetSeconds = std::max(1e-3, settings.timeBudgetSeconds - built);
  }
  Pass2RenderResult result = renderFinalGather(scene, mixture, camera, remaining, cancel, progress);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (auto& [key, value] : result.image.metadata)
    if (key == "renderSeconds") value = std::to_string(result.seconds);
  return result;
}

Pass2RenderResult renderFinalGather(const RenderScene& scene, const GatherMixture& mixture, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress) {
  validate(settings);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const char* method = settings.mode == GatherMode::Final ? "final" : "guided";

  ScopedFlushToZero callerFlush;  // the set-up below; renderProgressively covers the workers
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const LightSampler lights(scene);
  const GatherTracer tracer(scene, lights, mixture, pinhole, settings);

  SampleAccumulator acc(settings.width, settings.height, {"direct", "indirect", "firstpass", "albedo"});
  ProgressiveBudget budget;
  budget.width = settings.width;
  budget.height = settings.height;
  budget.samplesPerPixel = settings.samplesPerPixel;
  budget.timeBudgetSeconds = settings.timeBudgetSeconds;
  budget.secondsAlreadyUsed = elapsed();
  const ProgressiveOutcome outcome = renderProgressively(
      budget, cancel, progress, "pass2", std::string(method) + ", ",
      [&](const PixelTile& tile, uint32_t first, uint32_t end, uint64_t& rays, uint64_t& nonFinite) {
        renderTile(tracer, tile, settings.width, first, end, acc, rays, nonFinite);
      });

  Pass2RenderResult result;
  result.image = acc.resolve();
  result.samplesPerPixel = int(outcome.samplesPerPixel);
  result.seconds = elapsed();
  result.interrupted = outcome.interrupted;
  result.raysTraced = outcome.rays;
  result.nonFiniteSamples = outcome.nonFiniteSamples;
  result.image.metadata = {{"method", method},
                           {"spp", std::to_string(result.samplesPerPixel)},
                           {"seed", std::to_string(settings.seed)},
                           {"renderSeconds", std::to_string(result.seconds)},
                           {"maxDepth", std::to_string(settings.maxDepth)},
                           {"rays", std::to_string(result.raysTraced)},
                           {"alpha", std::to_string(settings.alpha)},
                           {"mirrorLight", settings.mirrorLight ? "1" : "0"},
                           {"causticStandIn", settings.causticStandIn ? "1" : "0"},
                           {"rouletteControlVariate", settings.rouletteControlVariate ? "1" : "0"},
                           {"shortRayFactor", std::to_string(settings.shortRayFactor)},
                           {"linkStandInSolidAngle", std::to_string(settings.linkStandInSolidAngle)},
                           {"smoothGather", settings.smoothGather && mixture.cornerValues() ? "1" : "0"}};
  if (result.nonFiniteSamples > 0)
    result.image.metadata.emplace_back("nonFiniteSamples", std::to_string(result.nonFiniteSamples));
  return result;
}

}  // namespace twopass
