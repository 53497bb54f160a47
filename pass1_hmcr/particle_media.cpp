#include "pass1_hmcr/particle_media.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "pass1_solution/volume_elements.h"

namespace twopass {

MediumFlight flyThroughMedia(const RenderScene& scene, const SceneMedia& media, Ray& ray, MediumStack& stack,
                             Rgb& power, RandomStream& rng, ParticleRecord& record) {
  MediumFlight flight;
  ray.direction = normalize(ray.direction);
  ray.tMax = kInfinity;
  for (int crossing = 0;; ++crossing) {
    ++record.rays;
    const std::optional<Hit> hit = scene.intersect(ray);
    const MediumIndex medium = stack.current();
    const MediumSegment inside = media.segment(medium, ray, hit ? hit->t : kInfinity);
    if (!inside.empty() && !isBlack(media.medium(medium).sigmaT())) {  // sigma 0 is vacuum
      flight.throughMedium = true;
      const float length = inside.end - inside.begin;
      Rgb next;
      if (media.absorbsOnly(medium)) {
        next = power * media.model(medium).transmittance(length);
      } else {
        // A fresh hero channel per flight: each flight is its own one-sample MIS over the
        // channels, so the weight is f / mean(p) and needs no path-long ratios.
        const int hero = std::min(2, int(rng.next1D() * 3.0f));
        const FreeFlight free = media.model(medium).sampleFreeFlight(length, rng.next1D(), hero);
        const float mix = meanOf(free.pdfRatio);
        next = mix > 0 ? power * free.weight / mix : Rgb(0.0f);
        if (free.scattered) {
          flight.collided = true;
          flight.medium = medium;
          flight.arrivingPower = power;
          const float t = inside.begin + free.distance;
          flight.point = ray.origin + ray.direction * t;
          flight.distance += t;
          record.absorbedInMedia += sumComponents(power) - sumComponents(next);
          power = next;
          return flight;
        }
      }
      record.absorbedInMedia += sumComponents(power) - sumComponents(next);
      power = next;
    }
    if (!hit) return flight;
    flight.distance += hit->t;
    if (!scene.material(hit->triangle).isIndexMatchedBoundary() || crossing == SceneMedia::kMaxCrossings) {
      flight.hit = hit;
      return flight;
    }
    // An invisible boundary: through it, tinted, into or out of its medium.
    const SurfacePoint boundary = scene.surfacePoint(ray, *hit);
    const Rgb next = power * scene.baseColor(boundary);
    record.absorbedPower += sumComponents(power) - sumComponents(next);
    power = next;
    if (isBlack(power)) return flight;
    media.cross(stack, boundary, ray.direction);
    ray = Ray{scene.spawnRayOrigin(boundary, ray.direction), ray.direction};
  }
}

int volumeReceiverDepth(const IterationContext& ctx, const SourceModel& source, const MediumFlight& flight,
                        float initialLuminance) {
  const VolumeElements& volumes = *ctx.volumes;
  const uint32_t root = volumes.rootOf(flight.medium);
  const float rootVolume = volumes.elements()[root].volume();
  const float minVolume = rootVolume * ctx.minVolumeFraction;
  const float scattered = volumes.scatteringLuminance(flight.medium) *
                          irradianceEstimate(source, flight.distance, 1.0f) *
                          (luminance(flight.arrivingPower) / initialLuminance);
  const float budget = ctx.settings->eps * ctx.phiMax;
  int depth = 0;
  float volume = rootVolume;
  while (depth < VolumeElements::kMaxLevel && volume * scattered >= budget && volume * 0.125f >= minVolume) {
    volume *= 0.125f;
    ++depth;
  }
  return depth;
}

Vec3 volumeSourcePoint(const IterationContext& ctx, uint32_t element, RandomStream& rng, MediumStack& stack,
                       uint32_t& rays) {
  const VolumeElements& volumes = *ctx.volumes;
  const MediumIndex medium = volumes.elements()[element].medium;
  // Where it, or else its nearest ancestor, first received: a point of the medium that light
  // reaches (an element that received only its share of an ancestor's deposits has none).
  Vec3 anchor(NAN);
  for (uint32_t e = element; e != kNoIndex && std::isnan(anchor.x); e = volumes.elements()[e].parent)
    anchor = (*ctx.volumeAnchors)[e];
  constexpr int kTries = 8;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    const float x = rng.next1D(), y = rng.next1D(), z = rng.next1D();
    const Vec3 point = volumes.pointIn(element, {x, y, z});
    stack = ctx.media->stackAt(point);
    if (stack.current() != medium) continue;
    // A box that a wall or a solid object crosses: start only where the anchor is seen, so no
    // light leaves from inside a block or from the room behind a wall.
    if (!std::isnan(anchor.x)) {
      ++rays;
      if (ctx.scene->occluded(Ray{point, anchor - point, 0.999f})) continue;
    }
    return point;
  }
  const Vec3 fallback = std::isnan(anchor.x) ? volumes.elements()[element].centre() : anchor;
  stack = ctx.media->stackAt(fallback);
  return fallback;
}

}  // namespace twopass
