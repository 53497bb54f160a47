// Next-event estimation through planar mirrors (pass 2, both modes). Light that reaches a
// diffuse point by way of a mirror (window -> steel hood -> wall) is a caustic: next-event
// estimation to the emitters cannot see it, and BSDF or link sampling finds it only when a
// gather ray happens to reflect into the emitter: the white speckles on the walls around the
// kitchen's hood in `final`, and a room lit only through a mirror (scenes/stress/mirror-room)
// that path sampling must find through a 0.003 sr opening.
//
// Pass 1 knows which mirrors matter at a gathering point: its links through a mirror name
// that mirror (kLinkSpecular). At a diffuse point x one of the mirror patches among the
// specular sources of x's links is chosen by their link probabilities, and a light point y is
// sampled as seen from x', the mirror image of x in the patch's plane. For a planar mirror
// the path x -> m -> y (m where the segment x' y crosses the plane) has the same direction
// density at x as x' -> y, so the light sampler's pdf applies unchanged. The sample counts if
// the ray from x first hits that mirror patch at m and nothing blocks m -> y.
//
// MIS (power heuristic) against the gather: a gather ray that reflects once in such a mirror
// patch and then hits an emitter gets weight p_gather^2 / (p_gather^2 + p_mirror^2), with
// p_mirror = P(patch | x) pdfDirect(x', y), and the mirror sample the complement. Only patches
// that are exactly planar count, for both strategies alike, so the weights of every path sum
// to one: all vertices in the patch's plane, and shading normals (if any) equal to its normal.
// Punctual lights are left out: no gather ray can reach them, and the reference path tracer
// does not see them through mirrors either.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/math.h"
#include "pass2_gather/gather_mixture.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {

// The mirror patches a gathering point's links came through, with the probability of each;
// they sum to `total` <= 1 (with probability 1 - total no mirror is tried).
struct MirrorChoice {
  static constexpr int kMaxMirrors = 16;
  int count = 0;
  float total = 0;
  std::array<uint32_t, kMaxMirrors> patch{};
  std::array<float, kMaxMirrors> probability{};
  float probabilityOf(uint32_t mirrorPatch) const;
};

// A light point seen through a mirror, not yet tested for visibility.
struct MirrorLightSample {
  Vec3 direction;  // unit, from the gathering point towards the mirror point
  Vec3 mirrorPoint;
  float mirrorDistance = 0;
  DirectLightSample light;  // sampled from the mirror image of the gathering point
  uint32_t patch = 0;
  float pdf = 0;  // solid angle at the gathering point, mirror choice included
};

class MirrorLight {
 public:
  // All references must outlive this object. Finds the exactly planar mirror patches.
  MirrorLight(const RenderScene& scene, const LightSampler& lights, const GatherMixture& mixture);

  // The planar mirrors among the specular sources of the gathering point's links, chosen in
  // proportion to their link probability; where mirror links hold less than `fullShare` of
  // it, a mirror is tried only with probability share / fullShare (little light through
  // mirrors: two rays are not worth it every time, but a bright emitter seen in a mirror must
  // keep a mirror-light pdf for MIS, or its rare gather hits are fireflies). A function of
  // the gathering point only, so MIS stays exact.
  void choicesAt(const GatherSources& sources, float fullShare, MirrorChoice& out) const;

  // Picks a mirror (uMirror) and a light point (uLight, uPoint) as seen from the mirror image
  // of `origin`; nullopt when the light is behind the mirror, punctual, or black.
  std::optional<MirrorLightSample> propose(const MirrorChoice& choice, Vec3 origin, float uMirror, float uLight,
                                           Vec2 uPoint) const;

  // Whether the sample's path exists: the ray from `origin` first hits the chosen patch at
  // the mirror point and nothing blocks the mirror -> light leg. Returns the mirror's
  // reflectance there (black when the path does not exist).
  Rgb reflectanceIfVisible(const MirrorLightSample& sample, Vec3 origin, uint32_t* rays) const;

  // The patch of a hit if it is one of the planar mirror patches, kNoIndex otherwise.
  uint32_t planarMirrorPatch(const SurfacePoint& point) const;

  // Solid-angle pdf at `origin` of propose() producing the path origin -> mirrorPatch ->
  // `lightPoint` on emissive `triangle` (0 when the choice does not hold the mirror).
  float pdf(const MirrorChoice& choice, uint32_t mirrorPatch, Vec3 origin, uint32_t triangle, Vec3 lightPoint) const;

  bool isPlanarMirror(uint32_t patch) const { return planar_[patch] != 0; }

 private:
  Vec3 mirrorImage(uint32_t mirrorPatch, Vec3 point) const;
  // Whether a point of the patch's plane lies outside the patch by more than float rounding:
  // then no ray can meet the patch there. Most proposals on small mirrors (handles, the hood's
  // rim) are such, and this test saves their ray.
  bool clearlyOutside(uint32_t patch, Vec3 pointOnPlane) const;

  const RenderScene& scene_;
  const LightSampler& lights_;
  const GatherMixture& mixture_;
  std::vector<uint8_t> planar_;  // per patch: isExactlyPlanarMirror
  // The mixture's specular entries whose patch is a planar mirror, in their order, and per
  // entry how many of those come before it: choicesAt reads only these (most specular
  // sources are glass, or curved steel, which it would otherwise skip one by one).
  std::vector<GatherMixture::SpecularEntry> planarEntries_;
  std::vector<uint32_t> planarBefore_;
};

}  // namespace twopass
