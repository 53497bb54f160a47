#include "photonmap/photon_tracer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/rng.h"
#include "materials/bsdf.h"

namespace twopass {
namespace {

using Clock = std::chrono::steady_clock;

constexpr uint64_t kGlobalMapKey = 0, kCausticMapKey = 1;  // the `pass` key of the random numbers
constexpr uint64_t kBatchPhotons = 1 << 15;  // photons emitted between checks of counts and time
constexpr uint64_t kChunkPhotons = 512;      // one parallel task's photons (fixed: determinism)
// Of a time budget, the global map's share when there are caustic photons to trace too.
constexpr double kGlobalTimeShare = 0.6;

// The deposits of one chunk of photons, in photon order, with how many each photon made.
struct ChunkDeposits {
  std::vector<Photon> photons;
  std::vector<uint16_t> perPhoton;
  uint64_t rays = 0;
};

bool sceneHasSpecular(const RenderScene& scene) {
  for (uint32_t t = 0; t < scene.triangleCount(); ++t) {
    const Material& m = scene.material(t);
    if (m.isSpecular() && !m.isIndexMatchedBoundary()) return true;
  }
  return false;
}

Photon makePhoton(const SurfacePoint& point, Vec3 direction, Rgb power) {
  const Vec3 facing = dot(point.shadingNormal, direction) <= 0.0f ? point.shadingNormal : -point.shadingNormal;
  return {point.position, power, encodeUnitVector(direction), encodeUnitVector(facing)};
}

// One photon's path; its deposits are appended to `out` (power not yet divided by the count
// emitted). Caustic photons are stored only at the first diffuse hit after mirrors or glass.
uint16_t tracePhoton(const RenderScene& scene, const LightSampler& lights, const PhotonMapSettings& settings,
                     uint64_t mapKey, uint64_t index, std::vector<Photon>& out, uint64_t& rays) {
  RandomStream rng(settings.seed, mapKey, index);
  const float uLight = rng.next1D();
  const Vec2 uPosition = rng.next2D(), uDirection = rng.next2D();
  const EmissionSample emission = lights.sampleEmission(uLight, uPosition, uDirection);
  Rgb power = emission.power;
  if (isBlack(power)) return 0;
  Ray ray{emission.position, emission.direction};
  if (emission.light < lights.lightCount() && lights.lights()[emission.light].kind == LightKind::Triangle)
    ray.origin = offsetRayOrigin(emission.position, emission.normal, emission.direction);
  const bool caustic = mapKey == kCausticMapKey;
  bool throughSpecular = false;
  uint16_t stored = 0;
  for (int bounce = 0; bounce < settings.maxBounces; ++bounce) {
    ++rays;
    const std::optional<Hit> hit = scene.intersect(ray);
    if (!hit) break;
    const SurfacePoint point = scene.surfacePoint(ray, *hit);
    const Material& material = scene.description().materials[point.material];
    const Vec3 direction = normalize(ray.direction);
    if (material.isIndexMatchedBoundary()) {  // passed straight through, tinted
      power *= scene.baseColor(point);
      ray = Ray{scene.spawnRayOrigin(point, direction), direction};
      if (isBlack(power)) break;
      continue;
    }
    const bool specular = material.isSpecular();
    if (!specular) {
      if (!caustic || throughSpecular) {
        out.push_back(makePhoton(point, direction, power));
        ++stored;
      }
      if (caustic) break;
    } else if (caustic) {
      throughSpecular = true;
    }
    if (caustic && !throughSpecular) break;  // the first hit was diffuse: not a caustic path
    const Bsdf bsdf(material.kind, scene.baseColor(point), material.ior, point.shadingNormal, point.geometricNormal);
    const float uLobe = rng.next1D();
    const Vec2 u = rng.next2D();
    const float uRoulette = rng.next1D();
    const std::optional<BsdfSample> sample = bsdf.sample(-direction, uLobe, u, TransportMode::Importance);
    if (!sample) break;
    // Russian roulette by the bounce's weight (the albedo at a diffuse surface): survivors
    // carry weight / p, at most the power they had.
    const float survival = std::min(1.0f, maxComponent(sample->weight));
    if (!(uRoulette < survival)) break;
    power *= sample->weight / survival;
    ray = Ray{scene.spawnRayOrigin(point, sample->direction), sample->direction};
  }
  return stored;
}

// Emits photons of one map in batches until `target` are stored, `maxEmitted` have been
// emitted, `deadline` passes (Clock::time_point::max(): never) or `cancel` fires. Returns the photons (power divided by the
// number emitted) and sets *emitted.
std::vector<Photon> traceMap(const RenderScene& scene, const LightSampler& lights, const PhotonMapSettings& settings,
                             uint64_t mapKey, uint64_t target, uint64_t maxEmitted,
                             Clock::time_point deadline, const CancelToken* cancel,
                             const ProgressCallback& progress, PhotonStatistics& statistics, uint64_t* emitted) {
  std::vector<Photon> photons;
  *emitted = 0;
  const char* name = mapKey == kGlobalMapKey ? "global" : "caustic";
  const auto start = Clock::now();
  while (photons.size() < target && *emitted < maxEmitted) {
    if (cancel && cancel->cancelled()) {
      statistics.interrupted = true;
      break;
    }
    if (Clock::now() >= deadline) break;
    const uint64_t first = *emitted;
    const uint64_t count = std::min(kBatchPhotons, maxEmitted - first);
    const uint64_t chunks = (count + kChunkPhotons - 1) / kChunkPhotons;
    std::vector<ChunkDeposits> deposits(chunks);
    tbb::parallel_for(uint64_t(0), chunks, [&](uint64_t c) {
      ChunkDeposits& chunk = deposits[c];
      const uint64_t begin = first + c * kChunkPhotons, end = std::min(first + count, begin + kChunkPhotons);
      chunk.perPhoton.reserve(end - begin);
      for (uint64_t i = begin; i < end; ++i)
        chunk.perPhoton.push_back(tracePhoton(scene, lights, settings, mapKey, i, chunk.photons, chunk.rays));
    });
    // In photon order; the last photon emitted is the one that fills the map.
    for (const ChunkDeposits& chunk : deposits) {
      statistics.rays += chunk.rays;
      size_t next = 0;
      for (const uint16_t n : chunk.perPhoton) {
        if (photons.size() >= target) break;
        photons.insert(photons.end(), chunk.photons.begin() + long(next), chunk.photons.begin() + long(next + n));
        next += n;
        ++*emitted;
      }
    }
    if (progress) {
      double done = double(photons.size()) / double(target);
      if (deadline != Clock::time_point::max()) {
        const double total = std::chrono::duration<double>(deadline - start).count();
        done = std::max(done, total > 0 ? std::chrono::duration<double>(Clock::now() - start).count() / total : 1.0);
      }
      progress({"photons", std::clamp(done, 0.0, 1.0),
                std::string(name) + " map " + std::to_string(photons.size()) + " photons"});
    }
  }
  if (*emitted > 0) {
    const float scale = 1.0f / float(*emitted);
    for (Photon& photon : photons) photon.power *= scale;
  }
  return photons;
}

}  // namespace

void validatePhotonMapSettings(const PhotonMapSettings& s) {
  if (s.globalPhotons < 1 || s.globalPhotons > (uint64_t(1) << 32))
    throw InputError("photon map: the global photon count must be 1 to 2^32, not " + std::to_string(s.globalPhotons));
  if (s.causticPhotons > (uint64_t(1) << 32))
    throw InputError("photon map: the caustic photon count must be at most 2^32, not " +
                     std::to_string(s.causticPhotons));
  if (s.neighbours < 1 || s.neighbours > 4096)
    throw InputError("photon map: the neighbours must be 1 to 4096, not " + std::to_string(s.neighbours));
  if (!(s.maxRadius >= 0) || !std::isfinite(s.maxRadius))
    throw InputError("photon map: the maximum radius must be a positive number of metres");
  if (s.maxBounces < 1) throw InputError("photon map: the photon bounces must be at least 1");
  if (!(s.timeBudgetSeconds >= 0) || !std::isfinite(s.timeBudgetSeconds))
    throw InputError("photon map: the time budget must be a non-negative number of seconds");
}

float defaultPhotonRadius(const RenderScene& scene) {
  const Bounds3 b = scene.bounds();
  return length(b.diagonal()) / PhotonMapSettings::kDiagonalsPerRadius;
}

PhotonMaps tracePhotonMaps(const RenderScene& scene, const LightSampler& lights, const PhotonMapSettings& settings,
                           const ProgressCallback& progress, const CancelToken* cancel) {
  validatePhotonMapSettings(settings);
  const auto start = Clock::now();
  PhotonMaps maps;
  maps.settings = settings;
  if (!(maps.settings.maxRadius > 0)) maps.settings.maxRadius = defaultPhotonRadius(scene);
  PhotonStatistics& s = maps.statistics;
  s.hasSpecular = sceneHasSpecular(scene);
  const bool lit = lights.lightCount() > 0 && !isBlack(lights.totalPower());
  const bool caustics = lit && s.hasSpecular && settings.causticPhotons > 0;
  const double budget = settings.timeBudgetSeconds;
  const auto deadlineAfter = [&](double seconds) {
    if (budget <= 0) return Clock::time_point::max();
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  };
  std::vector<Photon> global, caustic;
  if (lit)
    global = traceMap(scene, lights, settings, kGlobalMapKey, settings.globalPhotons,
                      settings.globalPhotons * PhotonMapSettings::kGlobalEmissionFactor,
                      deadlineAfter(budget * (caustics ? kGlobalTimeShare : 1.0)), cancel, progress, s, &s.globalEmitted);
  if (caustics) {
    const double left = budget - std::chrono::duration<double>(Clock::now() - start).count();
    caustic = traceMap(scene, lights, settings, kCausticMapKey, settings.causticPhotons,
                       settings.causticPhotons * PhotonMapSettings::kCausticEmissionFactor,
                       deadlineAfter(std::max(left, 0.0)), cancel,
                       progress, s, &s.causticEmitted);
  }
  s.tracingSeconds = std::chrono::duration<double>(Clock::now() - start).count();
  const auto buildStart = Clock::now();
  maps.global = PhotonMap(std::move(global));
  maps.caustic = PhotonMap(std::move(caustic));
  s.buildSeconds = std::chrono::duration<double>(Clock::now() - buildStart).count();
  return maps;
}

}  // namespace twopass
