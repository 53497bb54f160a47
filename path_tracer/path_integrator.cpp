#include "path_tracer/path_integrator.h"


#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/flush_to_zero.h"
#include "core/progressive_tiles.h"
#include "path_tracer/path_tracer.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {

namespace {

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

void renderTile(const PathTracer& tracer, const PixelTile& tile, int width, uint32_t firstSample, uint32_t endSample,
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

  Accumulator acc(size_t(settings.width) * size_t(settings.height));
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
  result.image = resolve(acc, settings);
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
