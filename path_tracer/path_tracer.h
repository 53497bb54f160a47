// The per-thread worker of the reference path tracer: one camera path per sample.
// Unidirectional, unbiased for the material model: next-event estimation with multiple
// importance sampling (power heuristic) at diffuse vertices, emission seen after a
// specular bounce or directly at full weight, Russian roulette after a few bounces.
// Through participating media (scene/scene_media.h): free flights sampled per segment (a hero
// channel with MIS over the channels for the whole path), next-event estimation from points in
// media with MIS against Henyey-Greenstein sampling and, towards point and spot lights, against
// equiangular sampling of each segment; transmittance along shadow rays, and index-matched
// boundaries crossed as if absent. A scene without media runs the loop compiled without them.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "media/medium_stack.h"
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

  // Where a free flight ended in a collision: what its next-event estimation needs to weigh
  // itself against equiangular sampling of the same segment.
  struct Collision {
    Vec3 origin, direction;  // the ray, unit direction
    MediumSegment segment;
    MediumIndex medium = kVacuum;
    Vec3 point;
    float t = 0;            // of the point along the ray
    float heroDensity = 0;  // the hero channel's free-flight density at the collision
    float prefixRatio = 1;  // mean of the path's channel density ratios before the segment
  };
  // MIS weight (balance heuristic) of next-event estimation at a collision towards a point or
  // spot light chosen with probability `choice`, against equiangular sampling of the segment.
  float collisionWeight(const Collision& c, Rgb channelPdfs, uint32_t light, float choice) const;
  // Equiangular sampling of a segment through a scattering medium towards one point or spot
  // light: the light it adds (times the path's throughput and over the mean of the ratios
  // before the segment, as all of the path's light), weighted against next-event estimation
  // at free-flight collisions. `u`: the light's choice and the distance.
  Rgb equiangularDirect(const Ray& ray, const MediumSegment& segment, MediumIndex medium, const MediumStack& media,
                        Rgb prefixPdfs, Vec2 u, uint32_t& rays) const;

  const RenderScene& scene_;
  const LightSampler& lights_;
  const PinholeCamera& camera_;
  PathTracerSettings settings_;
  SceneMedia media_;
  MediumStack cameraMedia_;  // the media the camera is in
  std::vector<uint32_t> pointLights_;  // point and spot lights (indices into lights_.lights())
};

}  // namespace twopass
