// Direct light in media for the path tracer: the distance strategies that find light
// scattered from one segment of a path through a scattering medium, and their MIS weights.
//  - Free flight (the path's own collisions): next-event estimation at the collision.
//  - Forced (thin segments seen from the camera, directly or through mirrors and glass): a
//    distance drawn inside the segment from an exponential of the mean extinction truncated to
//    it, then next-event estimation there, so a thin medium, which most free flights cross
//    without a collision, still gets one light sample per camera ray (sunbeams in dust). Deeper
//    segments, whose light is averaged over many paths anyway, do without its shadow ray.
//  - Equiangular towards one point or spot light (media/equiangular.h), where rays pass close
//    to it.
// Light reached by phase sampling after a collision is the fourth strategy (area lights).
// All are weighed by the balance heuristic over their joint densities. Densities are relative
// to the path's hero-channel density before the segment and do not depend on the hero
// channel (media/medium.h), so the weights keep MIS over channels unbiased.
#pragma once

#include <cstdint>
#include <vector>

#include "media/medium_stack.h"
#include "scene/light_sampler.h"
#include "scene/scene_media.h"

namespace twopass {

// One segment through a scattering medium, as its strategies see it.
struct MediumSegmentView {
  Vec3 origin, direction;  // the ray, unit direction
  MediumSegment segment;   // [begin, end) in the medium
  MediumIndex medium = kVacuum;
  Rgb prefixPdfs{1.0f};    // the path's channel density ratios before the segment
  bool forced = false;     // the forced strategy runs on this segment
};

class MediumDirectLight {
 public:
  // Segments thinner than this optical depth (mean over channels) get the forced strategy.
  static constexpr float kForcedBelowDepth = 2.0f;

  MediumDirectLight(const RenderScene& scene, const LightSampler& lights, const SceneMedia& media);

  bool hasPointLights() const { return !pointLights_.empty(); }
  // `seenFromCamera`: no non-specular vertex before the segment (the forced strategy's place).
  MediumSegmentView view(const Ray& ray, const MediumSegment& segment, MediumIndex medium, Rgb prefixPdfs,
                         bool seenFromCamera) const;

  // Next-event estimation at distance t towards `light`, the distance found by a free-flight
  // collision or (`forcedDistance`) by the forced strategy: its MIS weight. `phasePdf` is the
  // phase function's pdf of the light's direction (0 when light is not found by phase
  // sampling at all).
  float nextEventWeight(const MediumSegmentView& v, float t, const DirectLightSample& light, float phasePdf,
                        bool forcedDistance) const;
  // The MIS weight of an emitter hit by phase sampling after a free-flight collision at t:
  // `lightPdf` the solid-angle pdf next-event estimation would have had for it.
  float phaseHitWeight(const MediumSegmentView& v, float t, float phasePdf, float lightPdf) const;

  // The forced and equiangular strategies of a segment: the light they add, to be multiplied by
  // the path's throughput before the segment and divided, as all of the path's light, by the
  // mean of its ratios before the segment. `u` and `uPoint`: their random numbers.
  Rgb forced(const MediumSegmentView& v, Vec2 u, Vec2 uPoint, const MediumStack& media, bool phaseHits,
             uint32_t& rays) const;
  Rgb equiangular(const MediumSegmentView& v, Vec2 u, const MediumStack& media, uint32_t& rays) const;

 private:
  float freeFlightDensity(const MediumSegmentView& v, float t) const;
  float forcedDensity(const MediumSegmentView& v, float t) const;
  float equiangularDensity(const MediumSegmentView& v, float t, uint32_t light) const;  // choice included
  Rgb inScattered(const MediumSegmentView& v, float t, const DirectLightSample& light, const MediumStack& media,
                  uint32_t& rays, float* phasePdf) const;

  const RenderScene& scene_;
  const LightSampler& lights_;
  const SceneMedia& media_;
  std::vector<uint32_t> pointLights_;  // point and spot lights (indices into lights_.lights())
  std::vector<int32_t> pointLightSlot_;  // per light: its index in pointLights_, -1 for others
};

}  // namespace twopass
