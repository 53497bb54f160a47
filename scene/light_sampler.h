// Every light of a scene in one list: emissive triangles (Lambertian emitters, front face
// only unless the material is double-sided) and KHR_lights_punctual point, spot and
// directional lights. Particles choose a light in proportion to its power (luminance);
// next-event estimation, in scenes of up to kMaxWeightedLights lights, in proportion to an
// estimate of the irradiance each delivers at the reference point (directWeights below), so
// that a small lamp near the point is not drowned by a large window far away.
//
// Two uses, for both passes (this file knows neither):
//  - next-event estimation from a shading point (sampleDirect / pdfDirect for MIS);
//  - shooting particles from the lights (power, sampleEmission).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "scene/render_scene.h"

namespace twopass {

enum class LightKind : uint8_t { Triangle, Point, Spot, Directional };

struct LightInfo {
  LightKind kind = LightKind::Triangle;
  uint32_t index = 0;  // triangle id (Triangle) or index into SceneDescription::lights
  Rgb power{0.0f};     // emitted flux, W
};

// A point on a light as seen from a reference point, for next-event estimation.
struct DirectLightSample {
  Vec3 position;          // on the light (Directional: none, see `distance`)
  Vec3 normal{0.0f};      // the emitter's normal towards the reference side (Triangle only)
  Vec3 direction;         // unit, from the reference point to the light
  float distance = 0;     // to `position`; kInfinity for a directional light
  // Triangle: emitted radiance L towards the reference point (0 from a back face).
  // Delta lights: the irradiance at normal incidence, I * falloff / d^2 or E.
  Rgb radiance{0.0f};
  // Triangle: solid-angle pdf of the direction, light choice included.
  // Delta lights: the probability of having chosen this light.
  float pdf = 0;
  bool isDelta = false;
  uint32_t light = 0;  // index into lights()
};

// A particle leaving a light: carries `power` (W) along `direction` from `position`.
struct EmissionSample {
  Vec3 position;
  Vec3 direction;      // unit
  Vec3 normal{0.0f};   // emitting side's normal (Triangle only), dot(normal, direction) > 0
  Rgb power{0.0f};     // flux the sample carries: the light's power / probability of choosing it
  uint32_t light = 0;  // index into lights()
  uint32_t triangle = 0;  // Triangle lights: the emitting triangle and barycentrics
  float b1 = 0, b2 = 0;
};

class LightSampler {
 public:
  // Collects the lights of a built scene (which must outlive the sampler). A scene without
  // lights is allowed (all samples then have pdf 0).
  explicit LightSampler(const RenderScene& scene);

  const std::vector<LightInfo>& lights() const { return lights_; }
  size_t lightCount() const { return lights_.size(); }
  Rgb totalPower() const { return totalPower_; }
  // The probability sampleEmission chooses light i (its share of the power).
  float selectionProbability(uint32_t light) const;
  // The probability sampleDirect from `reference` chooses light i.
  float directSelectionProbability(uint32_t light, Vec3 reference) const;
  // Above this many lights next-event estimation chooses by power (its per-point weights
  // cost a pass over every light).
  static constexpr size_t kMaxWeightedLights = 64;
  // The part of next-event estimation's light choice spread evenly over the lights that
  // reach the point (the rest follows the estimate).
  static constexpr float kEvenShare = 0.2f;
  // Index into lights() of an emissive triangle, -1 when the triangle does not emit.
  int32_t lightOfTriangle(uint32_t triangle) const { return triangleLight_[triangle]; }

  // Next-event estimation from `reference`: picks a light with uLight (by the per-point
  // weights, or by power in scenes with many lights), then a point with
  // uPoint: uniform in the solid angle a triangle subtends when that is at least 1e-3 sr
  // (Arvo's spherical triangle sampling), uniform over its area otherwise. pdf == 0 means
  // no usable sample.
  DirectLightSample sampleDirect(Vec3 reference, float uLight, Vec2 uPoint) const;

  // A point of one given light as sampleDirect would make it once that light is chosen (its
  // pdf without the choice's probability).
  DirectLightSample sampleDirectFrom(uint32_t light, Vec3 reference, Vec2 uPoint) const;

  // Solid-angle pdf with which sampleDirect from `reference` produces the direction
  // towards `lightPoint` on emissive triangle `triangle` (0 if it does not emit).
  float pdfDirect(uint32_t triangle, Vec3 reference, Vec3 lightPoint) const;

  // Radiance an emissive triangle sends in direction `towardsViewer` (unit or not):
  // zero from the back of a one-sided emitter.
  Rgb emittedRadiance(uint32_t triangle, Vec3 towardsViewer) const;

  // A particle from the whole light set, the light chosen by power. Its power is the
  // chosen light's power divided by the choice probability (= totalPower in luminance).
  EmissionSample sampleEmission(float uLight, Vec2 uPosition, Vec2 uDirection) const;
  // A particle from one given light carrying that light's whole power: uniform area point
  // and cosine direction for triangles (a side chosen with uDirection.x for double-sided
  // ones), the falloff-weighted cone for spots, a disk covering the scene for directional.
  EmissionSample sampleEmissionFrom(uint32_t light, Vec2 uPosition, Vec2 uDirection) const;

  // Spot angular falloff of glTF KHR_lights_punctual for cosAngle between the spot axis
  // and the emitted direction: 1 inside the inner cone, 0 outside the outer, and
  // ((cos - cosOuter) / (cosInner - cosOuter))^2 between.
  static float spotFalloff(float cosAngle, float cosInner, float cosOuter);

 private:
  int chooseLight(float u, float* probability) const;
  // Per light, an estimate of the irradiance at normal incidence it delivers at `reference`
  // (unoccluded): triangle L A |cos_light| / d^2 from its centroid (at most L 2 pi), point
  // and spot I falloff / d^2, directional E, all luminance. Zero exactly where the light
  // cannot reach the point: behind a one-sided emitter's plane, outside a spot's cone.
  // Returns the sum; `weights` holds lightCount() values (<= kMaxWeightedLights), and
  // *reachingLights the number of them above zero.
  float directWeights(Vec3 reference, float* weights, size_t* reachingLights) const;
  // The probability of choosing a light of `weight`: the weights' share mixed with kEvenShare.
  static float directProbability(float weight, float sum, size_t reaching);
  int chooseDirect(Vec3 reference, float u, float* probability) const;
  DirectLightSample sampleTriangle(uint32_t light, Vec3 reference, Vec2 uPoint) const;
  Vec3 vertex(uint32_t triangle, int corner) const;
  // The triangle's solid angle from `reference` when it is sampled by solid angle, else 0.
  double subtendedSolidAngle(uint32_t triangle, Vec3 reference) const;
  DirectLightSample samplePunctual(uint32_t light, Vec3 reference) const;

  const RenderScene* scene_;
  std::vector<LightInfo> lights_;
  std::vector<int32_t> triangleLight_;
  std::vector<double> cdf_;  // cumulative selection weights, cdf_.back() == 1
  std::vector<float> probability_;
  // What directWeights reads (empty above kMaxWeightedLights lights): the triangles as
  // arrays, for the vectorized loop (triangles come first in lights_), then the punctual
  // lights.
  bool weighted_ = false;
  struct TriangleTargets {
    std::vector<float> x, y, z, nx, ny, nz;  // centroid and front normal
    std::vector<float> strength, cap;         // luminance(L) * area, luminance(L) * 2 pi
    std::vector<float> doubleSided;           // 1 or 0
  };
  TriangleTargets triangleTargets_;
  struct PunctualTarget {
    Vec3 position;
    Vec3 axis{0.0f};     // spot: its direction
    float strength = 0;  // luminance(I), or E for a directional light
    float cosInner = 1, cosOuter = 0;
    LightKind kind = LightKind::Point;
  };
  std::vector<PunctualTarget> punctualTargets_;
  Rgb totalPower_{0.0f};
  Vec3 sceneCenter_{0.0f};
  float sceneRadius_ = 0;  // bounding sphere of the scene, for directional lights
};

// A shadow ray from an (already offset) origin to a light sample, with tMax = 1 at the
// light; a point on an emitting triangle is moved off that triangle the same way (punctual
// lights have no surface).
Ray shadowRayTowards(const RenderScene& scene, const LightSampler& lights, Vec3 origin, const DirectLightSample& light);

}  // namespace twopass
