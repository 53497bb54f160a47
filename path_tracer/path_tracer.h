// The per-thread worker of the reference path tracer: one camera path per sample.
// Unidirectional, unbiased for the material model: next-event estimation with multiple
// importance sampling (power heuristic) at diffuse vertices, emission seen after a
// specular bounce or directly at full weight, Russian roulette after a few bounces.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "path_tracer/path_tracer_settings.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {

// What one camera path returns to the film.
struct PathSample {
  Rgb radiance{0.0f};
  Rgb albedo{0.0f};   // base colour of the first non-specular hit, tinted by the specular chain
  Vec3 normal{0.0f};  // first-hit shading normal, on the side facing the camera
  float depth = 0;    // first-hit distance along the camera ray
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
  PathSample trace(int x, int y, uint32_t sampleIndex) const;

 private:
  const RenderScene& scene_;
  const LightSampler& lights_;
  const PinholeCamera& camera_;
  PathTracerSettings settings_;
};

}  // namespace twopass
