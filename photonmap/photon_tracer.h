// Photon tracing (Jensen 1996): photons leave the lights in proportion to their power
// (LightSampler::sampleEmission, punctual and area lights), each carrying power / N for N
// photons emitted, bounce with the shared BSDF in flux mode (TransportMode::Importance) and
// end by Russian roulette on the bounce's weight (the albedo at a diffuse surface).
//
// Two maps, each from its own emission:
//  - global: a photon at every diffuse hit of every path, the first one from the light
//    included. Jensen keeps it: the map is read only through the final gather, at the
//    gather ray's hit, where it must stand for all the light arriving there (direct too);
//    the camera point's own direct light comes from next-event estimation instead.
//  - caustic: paths light -> mirror or glass (one or more) -> diffuse, stored at that
//    diffuse hit and ended. Photons are emitted until the map holds its count or
//    kCausticEmissionFactor x that many were emitted; a scene without mirror or glass
//    emits none (the map is empty). No projection map aims them at the specular objects.
//
// Photons are traced in batches of fixed size, in parallel in fixed chunks, and stored in
// photon-index order; every random number comes from (seed, map, photon index) (core/rng.h):
// the maps do not depend on the thread count. Participating media are ignored (vacuum).
#pragma once

#include <cstdint>

#include "core/cancel.h"
#include "core/progress.h"
#include "photonmap/photon_map.h"
#include "photonmap/photon_map_settings.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {

struct PhotonStatistics {
  uint64_t globalEmitted = 0, causticEmitted = 0;  // photons that left the lights
  uint64_t rays = 0;
  double tracingSeconds = 0;  // both maps' photons
  double buildSeconds = 0;    // both kd-trees
  bool hasSpecular = false;   // the scene has mirror or glass (else no caustic photons)
  bool interrupted = false;   // stopped by cancellation
};

struct PhotonMaps {
  PhotonMap global, caustic;
  PhotonMapSettings settings;  // as traced, maxRadius resolved
  PhotonStatistics statistics;
  size_t bytes() const { return global.bytes() + caustic.bytes(); }
};

// The scene's default radius of a radiance estimate: its bounding diagonal / kDiagonalsPerRadius.
float defaultPhotonRadius(const RenderScene& scene);

// Traces both maps and builds their kd-trees. With a time budget, photons are shot in
// batches until it is spent (the global map's share first, then the caustic map's) or the
// counts are stored; each map stops at its emission cap too (PhotonMapSettings); `cancel`
// stops it between batches (then statistics.interrupted).
PhotonMaps tracePhotonMaps(const RenderScene& scene, const LightSampler& lights, const PhotonMapSettings& settings,
                           const ProgressCallback& progress = {}, const CancelToken* cancel = nullptr);

}  // namespace twopass
