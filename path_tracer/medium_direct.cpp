#include "path_tracer/medium_direct.h"

#include <algorithm>
#include <cmath>

#include "media/equiangular.h"

namespace twopass {
namespace {

// The exponential of rate sigma truncated to [0, length): its density at s and a sample.
float truncatedExponentialDensity(float sigma, float length, float s) {
  const float mass = -std::expm1(-sigma * length);
  return mass > 1e-6f ? sigma * std::exp(-sigma * s) / mass : 1.0f / length;
}
float sampleTruncatedExponential(float sigma, float length, float u) {
  const float mass = -std::expm1(-sigma * length);
  if (!(mass > 1e-6f)) return u * length;
  return std::min(length, -std::log1p(-u * mass) / sigma);
}

}  // namespace

MediumDirectLight::MediumDirectLight(const RenderScene& scene, const LightSampler& lights, const SceneMedia& media)
    : scene_(scene), lights_(lights), media_(media), pointLightSlot_(lights.lightCount(), -1) {
  for (uint32_t i = 0; i < lights.lightCount(); ++i) {
    const LightKind kind = lights.lights()[i].kind;
    if (kind != LightKind::Point && kind != LightKind::Spot) continue;
    pointLightSlot_[i] = int32_t(pointLights_.size());
    pointLights_.push_back(i);
  }
}

MediumSegmentView MediumDirectLight::view(const Ray& ray, const MediumSegment& segment, MediumIndex medium,
                                          Rgb prefixPdfs, bool seenFromCamera) const {
  const float depth = meanOf(media_.medium(medium).sigmaT()) * (segment.end - segment.begin);
  const bool forced = seenFromCamera && lights_.lightCount() > 0 && depth < kForcedBelowDepth;
  return {ray.origin, ray.direction, segment, medium, prefixPdfs, forced};
}

float MediumDirectLight::freeFlightDensity(const MediumSegmentView& v, float t) const {
  const Rgb sigmaT = media_.medium(v.medium).sigmaT();
  return meanOf(v.prefixPdfs * sigmaT * media_.model(v.medium).transmittance(t - v.segment.begin));
}

float MediumDirectLight::forcedDensity(const MediumSegmentView& v, float t) const {
  if (!v.forced) return 0.0f;
  const float sigma = meanOf(media_.medium(v.medium).sigmaT());
  return meanOf(v.prefixPdfs) * truncatedExponentialDensity(sigma, v.segment.end - v.segment.begin, t - v.segment.begin);
}

float MediumDirectLight::equiangularDensity(const MediumSegmentView& v, float t, uint32_t light) const {
  if (pointLightSlot_[light] < 0) return 0.0f;
  const Vec3 position = scene_.description().lights[lights_.lights()[light].index].position;
  const EquiangularFrame frame(v.origin, v.direction, position, v.segment.begin, v.segment.end);
  return meanOf(v.prefixPdfs) * frame.density(t) / float(pointLights_.size());
}

float MediumDirectLight::nextEventWeight(const MediumSegmentView& v, float t, const DirectLightSample& light,
                                         float phasePdf, bool forcedDistance) const {
  // Joint densities: a distance strategy times the light sample's pdf (choice and point), the
  // equiangular one with its own choice, and phase sampling after a free-flight collision.
  const float free = freeFlightDensity(v, t), forcedHere = forcedDensity(v, t);
  const float density = forcedDistance ? forcedHere : free;
  const float all = (free + forcedHere) * light.pdf + equiangularDensity(v, t, light.light) +
                    (light.isDelta ? 0.0f : free * phasePdf);
  return all > 0.0f ? density * light.pdf / all : 0.0f;
}

float MediumDirectLight::phaseHitWeight(const MediumSegmentView& v, float t, float phasePdf, float lightPdf) const {
  const float free = freeFlightDensity(v, t), forcedHere = forcedDensity(v, t);
  const float all = free * phasePdf + (free + forcedHere) * lightPdf;
  return all > 0.0f ? free * phasePdf / all : 0.0f;
}

Rgb MediumDirectLight::inScattered(const MediumSegmentView& v, float t, const DirectLightSample& light,
                                   const MediumStack& media, uint32_t& rays, float* phasePdf) const {
  *phasePdf = 0.0f;
  if (!(light.pdf > 0.0f) || isBlack(light.radiance)) return Rgb(0.0f);
  const Vec3 point = v.origin + v.direction * t;
  const Rgb visible = media_.transmittance(shadowRayTowards(scene_, lights_, point, light), media, rays);
  if (isBlack(visible)) return Rgb(0.0f);
  *phasePdf = media_.model(v.medium).phase(-v.direction, light.direction);
  return media_.model(v.medium).transmittance(t - v.segment.begin) * media_.medium(v.medium).sigmaS * visible *
         light.radiance * *phasePdf;
}

Rgb MediumDirectLight::forced(const MediumSegmentView& v, Vec2 u, Vec2 uPoint, const MediumStack& media,
                              bool phaseHits, uint32_t& rays) const {
  if (!v.forced) return Rgb(0.0f);
  const float sigma = meanOf(media_.medium(v.medium).sigmaT());
  const float length = v.segment.end - v.segment.begin;
  const float t = v.segment.begin + sampleTruncatedExponential(sigma, length, u.x);
  const DirectLightSample light = lights_.sampleDirect(v.origin + v.direction * t, u.y, uPoint);
  float phase = 0;
  const Rgb found = inScattered(v, t, light, media, rays, &phase);
  if (isBlack(found)) return found;
  const float weight = nextEventWeight(v, t, light, phaseHits ? phase : 0.0f, true);
  return found * (weight * meanOf(v.prefixPdfs) / (forcedDensity(v, t) * light.pdf));
}

Rgb MediumDirectLight::equiangular(const MediumSegmentView& v, Vec2 u, const MediumStack& media, uint32_t& rays) const {
  if (pointLights_.empty()) return Rgb(0.0f);
  const size_t count = pointLights_.size();
  const uint32_t light = pointLights_[std::min(count - 1, size_t(u.x * float(count)))];
  const Vec3 position = scene_.description().lights[lights_.lights()[light].index].position;
  const EquiangularFrame frame(v.origin, v.direction, position, v.segment.begin, v.segment.end);
  float pdf = 0;
  const float t = std::clamp(frame.sample(u.y, &pdf), v.segment.begin, v.segment.end);
  if (!(pdf > 0.0f)) return Rgb(0.0f);
  const Vec3 point = v.origin + v.direction * t;
  DirectLightSample sample = lights_.sampleDirectFrom(light, point, Vec2{0.0f, 0.0f});
  // Its pdf as next-event estimation's choice there would give it, for the other strategies'
  // densities; this strategy's own is the equiangular density with its uniform choice.
  sample.pdf = lights_.directSelectionProbability(light, point);
  float phase = 0;
  const Rgb found = inScattered(v, t, sample, media, rays, &phase);
  if (isBlack(found)) return found;
  const float density = equiangularDensity(v, t, light);
  const float free = freeFlightDensity(v, t), forcedHere = forcedDensity(v, t);
  const float weight = density / ((free + forcedHere) * sample.pdf + density);
  return found * (weight * meanOf(v.prefixPdfs) / density);
}

}  // namespace twopass
