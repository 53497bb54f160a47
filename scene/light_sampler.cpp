#include "scene/light_sampler.h"

#include <algorithm>
#include <cmath>

#include "materials/sampling.h"
#include "scene/spherical_triangle.h"

namespace twopass {

namespace {

struct SpotCone {
  float cosInner, cosOuter;
};

// glTF requires 0 <= inner < outer <= pi/2; a file violating it gets the nearest valid cone
// rather than NaNs (the loader reports the bad value).
SpotCone spotCone(const PunctualLight& light) {
  const float outer = std::clamp(light.outerConeAngle, 0.0f, kPi / 2);
  const float inner = std::clamp(light.innerConeAngle, 0.0f, outer);
  return {std::cos(inner), std::cos(outer)};
}

// Solid angle integral of the spot falloff: 2 pi [(1 - cosInner) + (cosInner - cosOuter) / 3]
// (the squared linear ramp in cos integrates to a third of its width).
float spotFalloffSolidAngle(const SpotCone& cone) {
  return 2.0f * kPi * ((1.0f - cone.cosInner) + (cone.cosInner - cone.cosOuter) / 3.0f);
}

Rgb punctualPower(const PunctualLight& light, float sceneRadius) {
  switch (light.kind) {
    case PunctualKind::Point: return light.intensity * (4.0f * kPi);
    case PunctualKind::Spot: return light.intensity * spotFalloffSolidAngle(spotCone(light));
    case PunctualKind::Directional: return light.intensity * (kPi * sceneRadius * sceneRadius);
  }
  return Rgb(0.0f);
}

// Below this solid angle a triangle is sampled uniformly by area: there the two densities
// hardly differ and float directions lose the precision spherical sampling needs.
constexpr double kMinSphericalSolidAngle = 1e-3;

}  // namespace

float LightSampler::spotFalloff(float cosAngle, float cosInner, float cosOuter) {
  if (cosAngle >= cosInner) return 1.0f;
  if (cosAngle <= cosOuter) return 0.0f;
  const float t = (cosAngle - cosOuter) / (cosInner - cosOuter);
  return t * t;
}

LightSampler::LightSampler(const RenderScene& scene) : scene_(&scene) {
  const SceneDescription& d = scene.description();
  const Bounds3 bounds = scene.bounds();
  sceneCenter_ = bounds.center();
  // A little larger than the bounding sphere so disk samples never start inside geometry.
  sceneRadius_ = 0.5f * length(bounds.diagonal()) * 1.01f + 1e-3f;

  triangleLight_.assign(scene.triangleCount(), -1);
  for (uint32_t t = 0; t < scene.triangleCount(); ++t) {
    const Material& m = scene.material(t);
    if (!m.isEmissive() || !(scene.triangleArea(t) > 0.0f)) continue;
    const float sides = m.doubleSided ? 2.0f : 1.0f;
    triangleLight_[t] = int32_t(lights_.size());
    lights_.push_back({LightKind::Triangle, t, m.emission * (kPi * scene.triangleArea(t) * sides)});
  }
  for (uint32_t i = 0; i < d.lights.size(); ++i) {
    const PunctualLight& light = d.lights[i];
    const Rgb power = punctualPower(light, sceneRadius_);
    if (!(luminance(power) > 0.0f)) continue;
    const LightKind kind = light.kind == PunctualKind::Point  ? LightKind::Point
                           : light.kind == PunctualKind::Spot ? LightKind::Spot
                                                              : LightKind::Directional;
    lights_.push_back({kind, i, power});
  }

  double total = 0;
  for (const LightInfo& light : lights_) {
    total += std::max(0.0, double(luminance(light.power)));
    totalPower_ += light.power;
  }
  cdf_.resize(lights_.size());
  probability_.resize(lights_.size());
  double running = 0;
  for (size_t i = 0; i < lights_.size(); ++i) {
    const double weight = std::max(0.0, double(luminance(lights_[i].power))) / total;
    probability_[i] = float(weight);
    running += weight;
    cdf_[i] = running;
  }
  if (!cdf_.empty()) cdf_.back() = 1.0;
}

float LightSampler::selectionProbability(uint32_t light) const { return probability_[light]; }

int LightSampler::chooseLight(float u, float* probability) const {
  if (lights_.empty()) return -1;
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
  const size_t i = std::min(size_t(it - cdf_.begin()), lights_.size() - 1);
  *probability = probability_[i];
  return int(i);
}

DirectLightSample LightSampler::sampleDirect(Vec3 reference, float uLight, Vec2 uPoint) const {
  float choice = 0;
  const int light = chooseLight(uLight, &choice);
  if (light < 0) return {};
  DirectLightSample s = lights_[size_t(light)].kind == LightKind::Triangle
                            ? sampleTriangle(uint32_t(light), reference, uPoint)
                            : samplePunctual(uint32_t(light), reference);
  s.pdf *= choice;
  s.light = uint32_t(light);
  return s;
}

Vec3 LightSampler::vertex(uint32_t triangle, int corner) const {
  const TriangleGeometry& g = scene_->description().geometry;
  return g.positions[g.indices[3 * triangle + uint32_t(corner)]];
}

double LightSampler::subtendedSolidAngle(uint32_t triangle, Vec3 reference) const {
  const double omega = sphericalTriangleSolidAngle(reference, vertex(triangle, 0), vertex(triangle, 1), vertex(triangle, 2));
  return omega >= kMinSphericalSolidAngle ? omega : 0.0;
}

DirectLightSample LightSampler::sampleTriangle(uint32_t light, Vec3 reference, Vec2 uPoint) const {
  const uint32_t triangle = lights_[light].index;
  const Vec3 n = scene_->triangleNormal(triangle);
  const Material& m = scene_->material(triangle);
  DirectLightSample s;
  const double omega = subtendedSolidAngle(triangle, reference);
  if (omega > 0.0) {
    // Uniform in solid angle: pdf 1 / omega, the point where the direction meets the plane.
    s.direction = sampleSphericalTriangle(reference, vertex(triangle, 0), vertex(triangle, 1), vertex(triangle, 2), uPoint);
    const float along = dot(s.direction, n);
    const float planeDistance = dot(vertex(triangle, 0) - reference, n);
    s.distance = planeDistance / along;
    if (!(s.distance > 0.0f) || !std::isfinite(s.distance)) return {};
    s.position = reference + s.direction * s.distance;
    const float cosLight = -along;
    if (cosLight < 0.0f && !m.doubleSided) return {};
    s.normal = cosLight > 0.0f ? n : -n;
    s.radiance = m.emission;
    s.pdf = float(1.0 / omega);
    return s;
  }
  s.position = scene_->sampleTrianglePoint(triangle, uPoint);
  const Vec3 toLight = s.position - reference;
  const float distanceSquared = lengthSquared(toLight);
  if (!(distanceSquared > 0.0f)) return {};
  s.distance = std::sqrt(distanceSquared);
  s.direction = toLight / s.distance;
  const float cosLight = -dot(n, s.direction);  // > 0: the reference sees the front
  if (cosLight == 0.0f || (cosLight < 0.0f && !m.doubleSided)) return {};
  s.normal = cosLight > 0.0f ? n : -n;
  s.radiance = m.emission;
  s.pdf = distanceSquared / (std::fabs(cosLight) * scene_->triangleArea(triangle));
  return s;
}

DirectLightSample LightSampler::samplePunctual(uint32_t light, Vec3 reference) const {
  const PunctualLight& p = scene_->description().lights[lights_[light].index];
  DirectLightSample s;
  s.isDelta = true;
  s.pdf = 1.0f;
  if (p.kind == PunctualKind::Directional) {
    s.direction = -p.direction;
    s.distance = kInfinity;
    s.position = reference + s.direction * (2.0f * sceneRadius_ + length(reference - sceneCenter_));
    s.radiance = p.intensity;
    return s;
  }
  const Vec3 toLight = p.position - reference;
  const float distanceSquared = lengthSquared(toLight);
  if (!(distanceSquared > 0.0f)) return {};
  s.position = p.position;
  s.distance = std::sqrt(distanceSquared);
  s.direction = toLight / s.distance;
  float falloff = 1.0f;
  if (p.kind == PunctualKind::Spot) {
    const SpotCone cone = spotCone(p);
    falloff = spotFalloff(dot(p.direction, -s.direction), cone.cosInner, cone.cosOuter);
    if (falloff == 0.0f) return {};
  }
  s.radiance = p.intensity * (falloff / distanceSquared);
  return s;
}

float LightSampler::pdfDirect(uint32_t triangle, Vec3 reference, Vec3 lightPoint) const {
  const int32_t light = triangleLight_[triangle];
  if (light < 0) return 0.0f;
  const Vec3 toReference = reference - lightPoint;
  const float distanceSquared = lengthSquared(toReference);
  if (!(distanceSquared > 0.0f)) return 0.0f;
  const float cosLight = dot(scene_->triangleNormal(triangle), toReference) / std::sqrt(distanceSquared);
  if (cosLight == 0.0f || (cosLight < 0.0f && !scene_->material(triangle).doubleSided)) return 0.0f;
  const double omega = subtendedSolidAngle(triangle, reference);
  if (omega > 0.0) return float(probability_[size_t(light)] / omega);
  return probability_[size_t(light)] * distanceSquared / (std::fabs(cosLight) * scene_->triangleArea(triangle));
}

Rgb LightSampler::emittedRadiance(uint32_t triangle, Vec3 towardsViewer) const {
  const Material& m = scene_->material(triangle);
  if (!m.isEmissive()) return Rgb(0.0f);
  if (!m.doubleSided && !(dot(scene_->triangleNormal(triangle), towardsViewer) > 0.0f)) return Rgb(0.0f);
  return m.emission;
}

EmissionSample LightSampler::sampleEmission(float uLight, Vec2 uPosition, Vec2 uDirection) const {
  float choice = 0;
  const int light = chooseLight(uLight, &choice);
  if (light < 0) return {};
  EmissionSample s = sampleEmissionFrom(uint32_t(light), uPosition, uDirection);
  s.power /= choice;
  return s;
}

EmissionSample LightSampler::sampleEmissionFrom(uint32_t light, Vec2 uPosition, Vec2 uDirection) const {
  const LightInfo& info = lights_[light];
  EmissionSample s;
  s.light = light;
  s.power = info.power;
  if (info.kind == LightKind::Triangle) {
    s.triangle = info.index;
    s.position = scene_->sampleTrianglePoint(info.index, uPosition, &s.b1, &s.b2);
    Vec3 n = scene_->triangleNormal(info.index);
    if (scene_->material(info.index).doubleSided) {
      // Each side emits half the power: pick one, reuse the number for the direction.
      if (uDirection.x < 0.5f) {
        uDirection.x *= 2.0f;
      } else {
        uDirection.x = std::min(2.0f * uDirection.x - 1.0f, 0x1.fffffep-1f);
        n = -n;
      }
    }
    s.normal = n;
    s.direction = normalize(Frame(n).toWorld(sampleCosineHemisphere(uDirection)));
    return s;
  }
  const PunctualLight& p = scene_->description().lights[info.index];
  switch (info.kind) {
    case LightKind::Point:
      s.position = p.position;
      s.direction = sampleUniformSphere(uDirection);
      break;
    case LightKind::Spot: {
      // Directions distributed exactly like the falloff, so every particle carries the
      // same power: the full-intensity cap, or the ramp with pdf in cos ~ (cos - cosOuter)^2.
      const SpotCone cone = spotCone(p);
      const float cap = 1.0f - cone.cosInner;
      const float ramp = (cone.cosInner - cone.cosOuter) / 3.0f;
      const float pCap = cap / (cap + ramp);
      float cosTheta;
      if (uDirection.x < pCap) {
        cosTheta = 1.0f - (uDirection.x / pCap) * cap;
      } else {
        const float u = (uDirection.x - pCap) / (1.0f - pCap);
        cosTheta = cone.cosOuter + (cone.cosInner - cone.cosOuter) * std::cbrt(u);
      }
      s.position = p.position;
      s.direction = normalize(Frame(p.direction).toWorld(directionFromCosine(cosTheta, uDirection.y)));
      break;
    }
    case LightKind::Directional: {
      const Frame frame(p.direction);
      const Vec2 disk = sampleUniformDisk(uPosition) * sceneRadius_;
      s.position = sceneCenter_ - p.direction * sceneRadius_ + frame.s * disk.x + frame.t * disk.y;
      s.direction = p.direction;
      break;
    }
    case LightKind::Triangle: break;
  }
  return s;
}

Ray shadowRayTowards(const RenderScene& scene, const LightSampler& lights, Vec3 origin, const DirectLightSample& light) {
  if (light.distance == kInfinity) return Ray{origin, light.direction, kInfinity};
  Vec3 target = light.position;
  if (!light.isDelta) {
    SurfacePoint onLight;
    onLight.position = light.position;
    onLight.triangle = lights.lights()[light.light].index;
    onLight.geometricNormal = scene.triangleNormal(onLight.triangle);
    target = scene.spawnRayOrigin(onLight, -light.direction);
  }
  // The target sits a few ULPs off the emitter, but t along a segment metres long carries the
  // rounding of the whole direction (about 1e-7 near t = 1, more at grazing angles), so the
  // emitter itself could be hit at a computed t <= 1: a wall 4 m from a window came out up to
  // 2x too dark, in streaks. Stopping a relative 1e-5 short clears that by two orders.
  constexpr float kShadowRayEnd = 1.0f - 1e-5f;
  return Ray{origin, target - origin, kShadowRayEnd};
}

}  // namespace twopass
