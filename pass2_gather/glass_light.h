// Next-event estimation through glass (pass 2, both modes). Light that reaches a diffuse point
// through a pane (a lamp behind a glass cover, a room behind a glass partition, a window with
// glazing) is blocked for ordinary next-event estimation: its shadow ray hits the glass. Only
// a gather ray that happens to refract through the pane into the emitter finds it, with weight
// 1 and, in a link mixture that does not name that glass, the BSDF's full 1 / alpha: on the
// office of scenes/ such paths are 70% of `guided`'s variance.
//
// The technique: the light sample of next-event estimation gives a direction w with the light
// sampler's solid-angle pdf p_L(w). When the shadow ray is blocked by glass, the ray along w
// is followed through the glass instead, refracting at every interface (never reflecting) and
// weighted by the transmittance (1 - F) there; if it then reaches an emitter, its radiance
// counts, divided by p_L(w). Through a flat pane the refracted ray leaves parallel to w, just
// offset, so it lands next to the sampled light point: the estimate is nearly constant. Through
// curved glass it lands elsewhere (or nowhere); the estimate stays unbiased, it is just no
// better than the gather there.
//
// Because the ray may reach another emitter than the one sampled, p_L(w) is the density of
// the direction, not of the light point: the sum over every emissive triangle the straight
// line from the origin crosses (occlusion ignored) of pdfDirect for its crossing point.
//
// MIS (power heuristic) against the gather, which produces the same path (diffuse point ->
// k refractions -> emitter) with the pdf p_mix(w) times its choices of refraction at the k
// interfaces, the product of (1 - F): both sides compute both values for the path, so the
// weights sum to one. Paths with any reflection, a mirror, or more than kMaxInterfaces
// interfaces are the gather's alone (weight 1); paths that would end beyond the depth limit
// are neither's.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "pass1_solution/specular_chain.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {

// What a ray that enters glass brings back from the emitter it reaches through it.
struct LightThroughGlass {
  Rgb radiance{0.0f};           // emitted radiance times the transmittance of every interface
  float choiceProbability = 0;  // product of (1 - F): the gather's chance of the same refractions
  // The refractions bent the ray (curved glass): a chain SpecularChain calls gather-only,
  // whose light final's caustic stand-in takes from pass 1 at the first gathering point.
  bool bent = false;
};

class GlassLight {
 public:
  // Refractions followed at most (a pane has two; a glass on a glass shelf, four).
  static constexpr int kMaxInterfaces = SpecularChain::kMaxRefractions;

  // Both references must outlive this object.
  GlassLight(const RenderScene& scene, const LightSampler& lights);

  // The scene has glass and 1 to LightSampler::kMaxWeightedLights emissive triangles (the
  // direction pdf loops over them; above that the technique is off, the gather alone counts).
  bool enabled() const { return enabled_; }

  // The light sampler's solid-angle density, from `origin`, of the direction `direction`
  // (unit): over every emissive triangle the straight line crosses, pdfDirect there.
  float directionPdf(Vec3 origin, Vec3 direction) const;

  // Follows `ray` (unit direction), whose first hit `firstHit` is glass, refracting at every
  // glass interface; black when it ends anywhere but on an emitter's emitting side within
  // `maxInterfaces` (at most kMaxInterfaces) refractions, or under total internal reflection.
  // The caller passes what its depth limit leaves, so that the technique makes no path the
  // gather could not make (their MIS weights would not sum to one).
  LightThroughGlass follow(const Ray& ray, const Hit& firstHit, int maxInterfaces, uint32_t* rays) const;

  bool isGlass(uint32_t triangle) const;

 private:
  const RenderScene& scene_;
  const LightSampler& lights_;
  bool enabled_ = false;
};

}  // namespace twopass
