// A pass-1 particle through participating media (issue 24): the flight to the next visible
// surface through the media the particle is in, with the same free-flight sampling as the
// reference path tracer (media/medium.h: a distance drawn from one channel's density, the
// channels weighed by the balance heuristic over them, unbiased in coloured media), and the
// refinement oracle's choice of the volume element a collision deposits into.
//
// At a collision the particle deposits the power it scatters (the albedo-weighted part) into
// the volume element there and ends, as at a diffuse surface: the element shoots it in the
// next iteration (stochastic Jacobi). The rest is booked absorbed in the medium. So no
// roulette: nothing is left to chance but the flight, and every watt of a particle is
// booked exactly once (deposited, absorbed or escaped).
#pragma once

#include <optional>

#include "core/rng.h"

#include "media/medium_stack.h"
#include "pass1_hmcr/particle_tracer.h"
#include "scene/render_scene.h"
#include "scene/scene_media.h"

namespace twopass {

// How the oracle sees the source: irradiance (luminance) it sends to a receiver at
// distance d whose normal makes cosReceiver with the path.
struct SourceModel {
  enum Kind { Area, Point, Directional, Volume } kind = Area;
  float area = 0;           // Volume: the square of the element's edge (keeps the estimate finite inside it)
  float radianceScale = 0;  // Area: luminance of B_src times cos at the source; Point, Volume: intensity I
};

inline float irradianceEstimate(const SourceModel& source, float distance, float cosReceiver) {
  switch (source.kind) {
    case SourceModel::Area:
      return source.radianceScale * source.area / (kPi * distance * distance + source.area) * cosReceiver;
    case SourceModel::Point:
      return source.radianceScale * cosReceiver / std::max(distance * distance, 1e-12f);
    case SourceModel::Directional:
      return source.radianceScale * cosReceiver;
    case SourceModel::Volume:
      return source.radianceScale * cosReceiver / (distance * distance + source.area);
  }
  return 0;
}

struct MediumFlight {
  std::optional<Hit> hit;      // the visible surface that ends the flight (none: escaped or collided)
  bool collided = false;
  Vec3 point;                  // the collision
  MediumIndex medium = kVacuum;
  Rgb arrivingPower{0.0f};     // the power that reached the collision, before it scattered
  float distance = 0;          // path length to the collision or the surface
  bool throughMedium = false;  // some medium segment was crossed
};

// Flies `ray` (made unit here) to its next visible surface: free flights through the medium
// of each segment, index-matched boundaries crossed as if absent (tinted, `stack` updated).
// Updates `power` (at a collision: the scattered power), `ray` (the last segment, for the
// surface point of the hit) and the record's rays and absorbed power.
MediumFlight flyThroughMedia(const RenderScene& scene, const SceneMedia& media, Ray& ray, MediumStack& stack,
                             Rgb& power, RandomStream& rng, ParticleRecord& record);

// The octree depth a collision deposits at: from the medium's root, one level down (an
// eighth of the volume) while the element would receive at least eps Phi_max of scattered
// power, V sigma_s E (E the oracle's irradiance estimate at `distance`), down to the
// minimum volume.
int volumeReceiverDepth(const IterationContext& ctx, const SourceModel& source, const MediumFlight& flight,
                        float initialLuminance);

// A start point for a particle from a volume element: uniform in its box, rejected (up to a
// few tries, then the element's first deposit) where the box pokes out of its medium. Sets
// `stack` to the media at the point.
Vec3 volumeSourcePoint(const IterationContext& ctx, uint32_t element, RandomStream& rng, MediumStack& stack,
                       uint32_t& rays);

}  // namespace twopass
