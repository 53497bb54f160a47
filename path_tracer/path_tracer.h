// The per-thread worker of the reference path tracer: one camera path per sample.
// Unidirectional, unbiased for the material model: next-event estimation with multiple
// importance sampling (power heuristic) at diffuse vertices, emission seen after a
// specular bounce or directly at full weight, Russian roulette after a few bounces.
// Through participating media (scene/scene_media.h): free flights sampled per segment (a hero
// channel with MIS over the channels for the whole path), next-event estimation from points in
// media with MIS against Henyey-Greenstein sampling, forced distances in thin segments and
// equiangular sampling towards point and spot lights (path_tracer/medium_direct.h);
// transmittance along shadow rays, and index-matched boundaries crossed as if absent. A scene without media runs the loop compiled without them.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "media/medium_stack.h"
#include "path_tracer/medium_direct.h"
#include "path_tracer/path_tracer_settings.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"
#include "scene/scene_media.h"

namespace twopass {

// What one camera path returns to the film.
struct PathSample {
  Rgb radiance{0.0f};
  // The part of `radiance` whose first non-specular vertex is in a medium (light scattered
  // in media towards the camera, directly or through mirrors and glass).
  Rgb volume{0.0f};
  // Base colour of the first non-specular hit (a medium's single-scattering albedo), tinted
  // by the specular chain.
  Rgb albedo{0.0f};
  Vec3 normal{0.0f};  // first-hit shading normal, on the side facing the camera (0 in a medium)
  float depth = 0;    // first-hit (or first-scattering) distance along the camera ray
  bool hitSomething = false;
  uint32_t rays = 0;  // rays traced (intersections and shadow rays)
};

class PathTracer {
 public:
  // Russian roulette starts at this scattering depth (number of bounces already made).
  static constexpr int kRouletteStartDepth = 3;

  // All references must outlive the tracer; it is stateless and safe to share.
  PathTracer(const RenderScene& scene, const LightSampler& lights, const PinholeCamera& camera,
             const PathTracerSettings& settings);

  // Sample `sampleIndex` of pixel (x, y); every random number is keyed by
  // (settings.seed, y * width + x, sampleIndex).
  PathSample trace(int x, int y, uint32_t sampleIndex) const {
    return media_.any() ? traceWith<true>(x, y, sampleIndex) : traceWith<false>(x, y, sampleIndex);
  }

  // The scene has participating media (and the tracer a volume layer to fill).
  bool hasMedia() const { return media_.any(); }

 private:
  template <bool kMedia>
  PathSample traceWith(int x, int y, uint32_t sampleIndex) const;

  // Where a free flight ended in a collision, with its segment for the MIS weights.
  struct Collision {
    MediumSegmentView view;
    float t = 0;  // along the segment's ray
    Vec3 point;
  };

  const RenderScene& scene_;
  const LightSampler& lights_;
  const PinholeCamera& camera_;
  PathTracerSettings settings_;
  SceneMedia media_;
  MediumStack cameraMedia_;  // the media the camera is in
  MediumDirectLight mediumDirect_;
};

}  // namespace twopass
