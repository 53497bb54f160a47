#include "radiosity/radiosity_solver.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/rng.h"

namespace twopass {
namespace {

using Clock = std::chrono::steady_clock;

// A receiver farther from the shooter's centroid than sqrt(kFarSquared x shooter area) (3.2
// element sizes) takes one sample of it instead of n: there the form factor varies little
// over the shooter and the visibility of one random point is as good an estimate, at a
// quarter of the rays (Wallace et al. adapt the shooter's samples to the distance too).
constexpr float kFarSquared = 10.0f;

// Index-matched surfaces a visibility ray may cross before it counts as blocked.
constexpr int kMaxBoundaryCrossings = 16;

RadiosityMesh buildMesh(const RenderScene& scene, const RadiositySettings& settings) {
  validateRadiositySettings(settings);
  return RadiosityMesh(scene, settings.elementSize > 0 ? settings.elementSize : defaultElementSize(scene));
}

// A uniform point in the triangle (p, q, r).
Vec3 pointInTriangle(Vec3 p, Vec3 q, Vec3 r, Vec2 u) {
  const float su = std::sqrt(u.x);
  const float b0 = 1.0f - su, b1 = u.y * su;
  return p * b0 + q * b1 + r * (1.0f - b0 - b1);
}

}  // namespace

void validateRadiositySettings(const RadiositySettings& s) {
  if (!(s.elementSize >= 0) || !std::isfinite(s.elementSize))
    throw InputError("radiosity: the element size must be a positive number of metres");
  if (!(s.unshotFraction > 0 && s.unshotFraction < 1))
    throw InputError("radiosity: the unshot fraction must lie in (0, 1), not " + std::to_string(s.unshotFraction));
  if (!(s.timeBudgetSeconds >= 0) || !std::isfinite(s.timeBudgetSeconds))
    throw InputError("radiosity: the time budget must be a non-negative number of seconds");
  if (s.shooterSamples < 1 || s.shooterSamples > 256)
    throw InputError("radiosity: the shooter samples must be 1 to 256, not " + std::to_string(s.shooterSamples));
}

Rgb RadiositySolution::ambientIrradiance() const {
  const std::vector<RadiosityElement>& elements = mesh.elements();
  double area = 0;
  double unshotSum[3] = {0, 0, 0}, albedoArea[3] = {0, 0, 0};
  for (size_t side = 0; side < unshot.size(); ++side) {
    if (!lit[side]) continue;
    const RadiosityElement& e = elements[side / 2];
    area += e.area;
    for (int c = 0; c < 3; ++c) {
      unshotSum[c] += unshot[side][c];
      albedoArea[c] += double(e.albedo[c]) * e.area;
    }
  }
  if (area <= 0) return Rgb(0.0f);
  Rgb ambient;
  for (int c = 0; c < 3; ++c) {
    const double meanAlbedo = std::min(albedoArea[c] / area, 0.999);
    ambient[c] = float(unshotSum[c] / area / (1.0 - meanAlbedo));
  }
  return ambient;
}

Rgb RadiositySolution::vertexRadiosity(uint32_t element, int k, int side) const {
  const RadiosityElement& e = mesh.elements()[element];
  return e.exitance[side] + e.albedo * irradiance[2 * size_t(e.vertices[k]) + size_t(side)];
}

RadiositySolver::RadiositySolver(const RenderScene& scene, const RadiositySettings& settings)
    : scene_(scene), settings_(settings), solution_{buildMesh(scene, settings), {}, {}, {}, {}}, lights_(scene) {
  const auto start = Clock::now();
  for (const Material& m : scene.description().materials) hasBoundaries_ |= m.isIndexMatchedBoundary();
  const std::vector<RadiosityElement>& elements = solution_.mesh.elements();
  const size_t vertices = solution_.mesh.vertexCount();
  solution_.irradiance.assign(2 * vertices, Rgb(0.0f));
  // Each vertex receives at the area-weighted mean of its elements' centroids.
  std::vector<Vec3> centroidSum(vertices, Vec3(0.0f));
  std::vector<float> areaSum(vertices, 0.0f);
  const std::vector<Vec3>& positions = solution_.mesh.positions();
  for (const RadiosityElement& e : elements) {
    const Vec3 centroid = (e.corner(positions, 0) + e.corner(positions, 1) + e.corner(positions, 2)) / 3.0f;
    for (uint32_t v : e.vertices) {
      centroidSum[v] += centroid * e.area;
      areaSum[v] += e.area;
    }
  }
  receivePoints_.resize(vertices);
  for (size_t v = 0; v < vertices; ++v) receivePoints_[v] = areaSum[v] > 0 ? centroidSum[v] / areaSum[v] : positions[v];
  newIrradiance_.assign(2 * vertices, Rgb(0.0f));
  solution_.unshot.assign(2 * elements.size(), Rgb(0.0f));
  solution_.lit.assign(2 * elements.size(), 0);
  RadiosityStatistics& stats = solution_.statistics;
  float best = 0;
  for (size_t e = 0; e < elements.size(); ++e)
    for (size_t side = 0; side < 2; ++side) {
      const Rgb power = elements[e].exitance[side] * elements[e].area;
      solution_.unshot[2 * e + side] = power;
      solution_.lit[2 * e + side] = !isBlack(power);
      stats.emittedPower += sumComponents(power);
      if (sumComponents(power) > best) {
        best = sumComponents(power);
        next_ = uint32_t(2 * e + side);
      }
    }
  for (uint32_t light = 0; light < lights_.lightCount(); ++light) {
    const LightInfo& info = lights_.lights()[light];
    if (info.kind == LightKind::Triangle || isBlack(info.power)) continue;
    unshotLights_.emplace_back(light, info.power);
    stats.emittedPower += sumComponents(info.power);
  }
  stats.unshotPower = stats.emittedPower;
  stats.bytes = solution_.mesh.bytes() +
                (solution_.irradiance.capacity() + newIrradiance_.capacity() + solution_.unshot.capacity()) * sizeof(Rgb) +
                solution_.lit.capacity() + receivePoints_.capacity() * sizeof(Vec3);
  stats.meshSeconds = std::chrono::duration<double>(Clock::now() - start).count();
}

float RadiositySolver::largestUnshot() const {
  if (const std::optional<size_t> light = nextLight()) return sumComponents(unshotLights_[*light].second);
  return solution_.unshot.empty() ? 0.0f : sumComponents(solution_.unshot[next_]);
}

std::optional<size_t> RadiositySolver::nextLight() const {
  std::optional<size_t> best;
  for (size_t i = 0; i < unshotLights_.size(); ++i)
    if (!best || sumComponents(unshotLights_[i].second) > sumComponents(unshotLights_[*best].second)) best = i;
  const float elementBest = solution_.unshot.empty() ? 0.0f : sumComponents(solution_.unshot[next_]);
  if (best && sumComponents(unshotLights_[*best].second) >= elementBest) return best;
  return std::nullopt;
}

bool RadiositySolver::visible(Vec3 from, Vec3 fromNormal, Vec3 to, Vec3 toNormal) const {
  const Vec3 origin = offsetRayOrigin(from, fromNormal, to - from);
  const Vec3 target = offsetRayOrigin(to, toNormal, from - to);
  if (!hasBoundaries_) return !scene_.occluded(Ray{origin, target - origin, 1.0f});
  // Through index-matched boundaries, which radiosity does not see.
  Ray ray{origin, target - origin, 1.0f};
  for (int crossing = 0; crossing <= kMaxBoundaryCrossings; ++crossing) {
    const std::optional<Hit> hit = scene_.intersect(ray);
    if (!hit) return true;
    if (!scene_.material(hit->triangle).isIndexMatchedBoundary()) return false;
    const SurfacePoint point = scene_.surfacePoint(ray, *hit);
    const Vec3 next = scene_.spawnRayOrigin(point, ray.direction);
    ray = Ray{next, target - next, 1.0f};
  }
  return false;
}

// Each vertex's new irradiance from the shooter, one task per block of vertices.
void RadiositySolver::receiverIrradiance(uint32_t shooter, uint8_t side, Rgb unshotRadiosity, uint64_t shot) {
  const RadiosityMesh& mesh = solution_.mesh;
  const RadiosityElement& s = mesh.elements()[shooter];
  const Vec3 a = s.corner(mesh.positions(), 0), b = s.corner(mesh.positions(), 1), c = s.corner(mesh.positions(), 2);
  const Vec3 mab = (a + b) * 0.5f, mbc = (b + c) * 0.5f, mca = (c + a) * 0.5f;
  // Four strata (the midpoint sub-triangles) from four samples on; below, the whole element.
  const Vec3 strata4[4][3] = {{a, mab, mca}, {mab, b, mbc}, {mca, mbc, c}, {mbc, mca, mab}};
  const Vec3 whole[3] = {a, b, c};
  const Vec3 centroid = (a + b + c) / 3.0f;
  const int n = settings_.shooterSamples;
  const int strataUsed = n >= 4 ? 4 : 1;
  const Vec3 shooterNormal = side ? -s.normal : s.normal;
  const std::vector<Vec3>& positions = receivePoints_;
  const std::vector<Vec3>& normals = mesh.vertexNormals();
  const uint64_t seed = settings_.seed;
  std::vector<Rgb>& out = newIrradiance_;
  uint64_t rays = 0;
  rays = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, positions.size(), 256), uint64_t(0),
      [&](const tbb::blocked_range<size_t>& range, uint64_t count) {
        for (size_t v = range.begin(); v != range.end(); ++v) {
          const Vec3 p = positions[v], normal = normals[v];
          float factor[2] = {0, 0};
          // The shooter is planar: a vertex behind its plane sees none of it.
          const Vec3 toCentroid = centroid - p;
          if (dot(shooterNormal, toCentroid) >= 0) {
            out[2 * v] = out[2 * v + 1] = Rgb(0.0f);
            continue;
          }
          // Far from the shooter one sample over the whole element does (see kFarSquared).
          const bool far = dot(toCentroid, toCentroid) > kFarSquared * s.area;
          const int samples = far ? 1 : n;
          const int strata = far ? 1 : strataUsed;
          RandomStream rng(seed, shot, v);
          for (int k = 0; k < samples; ++k) {
            const int stratum = k % strata;
            // Samples in this stratum: samples / strata, one more for the first samples % strata.
            const int inStratum = samples / strata + (stratum < samples % strata ? 1 : 0);
            const float weight = s.area / float(strata) / float(inStratum);
            const Vec3* t = strata == 4 ? strata4[stratum] : whole;
            const Vec3 x = pointInTriangle(t[0], t[1], t[2], rng.next2D());
            const Vec3 d = x - p;
            const float r2 = dot(d, d);
            if (!(r2 > 0)) continue;
            const float r = std::sqrt(r2);
            const float cosShooter = -dot(shooterNormal, d) / r;
            const float cosReceiver = dot(normal, d) / r;
            if (cosShooter <= 0 || cosReceiver == 0) continue;
            const int receiverSide = cosReceiver > 0 ? 0 : 1;
            const Vec3 receiverFacing = receiverSide ? -normal : normal;
            ++count;
            if (!visible(p, receiverFacing, x, shooterNormal)) continue;
            // Wallace's disc term keeps near samples finite; far away it would only bias the
            // one sample low (by A / (pi r^2), 1% in the furnace), so it is left out there.
            factor[receiverSide] += weight * cosShooter * std::fabs(cosReceiver) / (kPi * r2 + (far ? 0.0f : weight));
          }
          out[2 * v] = unshotRadiosity * factor[0];
          out[2 * v + 1] = unshotRadiosity * factor[1];
        }
        return count;
      },
      [](uint64_t x, uint64_t y) { return x + y; });
  solution_.statistics.rays += rays;
}

// Each vertex's irradiance from a punctual light: one shadow ray, on the side facing it.
void RadiositySolver::lightIrradiance(uint32_t light) {
  const std::vector<Vec3>& positions = receivePoints_;
  const std::vector<Vec3>& normals = solution_.mesh.vertexNormals();
  std::vector<Rgb>& out = newIrradiance_;
  const uint64_t rays = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, positions.size(), 256), uint64_t(0),
      [&](const tbb::blocked_range<size_t>& range, uint64_t count) {
        for (size_t v = range.begin(); v != range.end(); ++v) {
          out[2 * v] = out[2 * v + 1] = Rgb(0.0f);
          const DirectLightSample s = lights_.sampleDirectFrom(light, positions[v], Vec2{0.5f, 0.5f});
          const float cosReceiver = dot(normals[v], s.direction);
          if (isBlack(s.radiance) || cosReceiver == 0 || !std::isfinite(cosReceiver)) continue;
          const int side = cosReceiver > 0 ? 0 : 1;
          ++count;
          if (!visible(positions[v], side ? -normals[v] : normals[v], s.position, Vec3(0.0f))) continue;
          out[2 * v + size_t(side)] = s.radiance * std::fabs(cosReceiver);
        }
        return count;
      },
      [](uint64_t x, uint64_t y) { return x + y; });
  solution_.statistics.rays += rays;
}

std::optional<RadiosityShot> RadiositySolver::shootNext() {
  RadiosityStatistics& stats = solution_.statistics;
  RadiosityShot shot;
  shot.index = stats.shots;
  if (const std::optional<size_t> light = nextLight()) {
    shot.light = int32_t(unshotLights_[*light].first);
    shot.power = unshotLights_[*light].second;
    lightIrradiance(unshotLights_[*light].first);
    unshotLights_.erase(unshotLights_.begin() + std::ptrdiff_t(*light));
  } else {
    if (solution_.unshot.empty() || !(sumComponents(solution_.unshot[next_]) > 0)) return std::nullopt;
    shot.element = next_ / 2;
    shot.side = uint8_t(next_ % 2);
    shot.power = solution_.unshot[next_];
    receiverIrradiance(shot.element, shot.side, shot.power / solution_.mesh.elements()[shot.element].area, shot.index);
    solution_.unshot[next_] = Rgb(0.0f);
  }
  distribute(shot);
  return shot;
}

void RadiositySolver::distribute(RadiosityShot& shot) {
  RadiosityStatistics& stats = solution_.statistics;
  const std::vector<RadiosityElement>& elements = solution_.mesh.elements();
  // Serially in element order: the new light of each element side, the totals, the next shooter.
  double received = 0, absorbed = 0, unshotTotal = 0;
  float best = 0;
  uint32_t bestSide = 0;
  for (size_t e = 0; e < elements.size(); ++e) {
    const RadiosityElement& element = elements[e];
    for (size_t side = 0; side < 2; ++side) {
      Rgb mean{0.0f};
      for (int k = 0; k < 3; ++k) mean += newIrradiance_[2 * size_t(element.vertices[k]) + side];
      const Rgb power = mean * (element.area / 3.0f);
      Rgb& unshot = solution_.unshot[2 * e + side];
      if (!isBlack(power)) {
        const Rgb kept = power * element.albedo;
        unshot += kept;
        solution_.lit[2 * e + side] = 1;
        received += sumComponents(power);
        absorbed += sumComponents(power) - sumComponents(kept);
      }
      const float priority = sumComponents(unshot);
      unshotTotal += priority;
      if (priority > best) {
        best = priority;
        bestSide = uint32_t(2 * e + side);
      }
    }
  }
  for (size_t i = 0; i < newIrradiance_.size(); ++i) solution_.irradiance[i] += newIrradiance_[i];
  for (const auto& light : unshotLights_) unshotTotal += sumComponents(light.second);
  next_ = bestSide;
  shot.receivedPower = received;
  stats.absorbedPower += absorbed;
  stats.lostPower += sumComponents(shot.power) - received;
  stats.shotPower += sumComponents(shot.power);
  stats.unshotPower = unshotTotal;
  ++stats.shots;
}

RadiositySolution solveRadiosity(const RenderScene& scene, const RadiositySettings& settings,
                                 const ProgressCallback& progress, const CancelToken* cancel,
                                 const RadiosityShotCallback& onShot) {
  const auto start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  RadiositySolver solver(scene, settings);
  auto lastReport = start;
  const double target = settings.unshotFraction;
  const auto record = [&](RadiosityStatistics& s) {
    const double fraction = s.unshotFraction();
    if (fraction <= 1e-2 && s.secondsToUnshot1 < 0) {
      s.secondsToUnshot1 = elapsed();
      s.shotsToUnshot1 = s.shots;
    }
    if (fraction <= 1e-3 && s.secondsToUnshot01 < 0) {
      s.secondsToUnshot01 = elapsed();
      s.shotsToUnshot01 = s.shots;
    }
  };
  RadiosityStatistics& stats = solver.statistics();
  record(stats);
  while (stats.unshotFraction() > target) {
    if (settings.maxShots > 0 && stats.shots >= settings.maxShots) break;
    if (settings.timeBudgetSeconds > 0 && elapsed() >= settings.timeBudgetSeconds) break;
    if (cancel && cancel->cancelled()) {
      stats.interrupted = true;
      break;
    }
    const std::optional<RadiosityShot> shot = solver.shootNext();
    if (!shot) break;
    record(stats);
    if (onShot) onShot(solver, *shot);
    if (progress && Clock::now() - lastReport > std::chrono::milliseconds(200)) {
      lastReport = Clock::now();
      const double fraction = stats.unshotFraction();
      double done = fraction > 0 ? std::log(fraction) / std::log(target) : 1.0;
      if (settings.timeBudgetSeconds > 0) done = std::max(done, elapsed() / settings.timeBudgetSeconds);
      progress({"radiosity", std::clamp(done, 0.0, 1.0),
                "shot " + std::to_string(stats.shots) + ", unshot " + std::to_string(100 * fraction).substr(0, 5) +
                    "%"});
    }
  }
  stats.seconds = elapsed();
  return solver.take();
}

}  // namespace twopass
