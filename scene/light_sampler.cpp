#include "scene/light_sampler.h"

#include <algorithm>
#include <cmath>

#include "core/sampling.h"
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

  weighted_ = lights_.size() <= kMaxWeightedLights;
  if (!weighted_) return;
  for (const LightInfo& light : lights_) {
    if (light.kind == LightKind::Triangle) {
      const Material& m = scene.material(light.index);
      const Vec3 centroid = (vertex(light.index, 0) + vertex(light.index, 1) + vertex(light.index, 2)) / 3.0f;
      const Vec3 n = scene.triangleNormal(light.index);
      const float radiance = std::max(0.0f, luminance(m.emission));
      TriangleTargets& t = triangleTargets_;
      t.x.push_back(centroid.x);
      t.y.push_back(centroid.y);
      t.z.push_back(centroid.z);
      t.nx.push_back(n.x);
      t.ny.push_back(n.y);
      t.nz.push_back(n.z);
      t.strength.push_back(radiance * scene.triangleArea(light.index));
      t.cap.push_back(radiance * (2.0f * kPi));
      t.doubleSided.push_back(m.doubleSided ? 1.0f : 0.0f);
      continue;
    }
    const PunctualLight& p = d.lights[light.index];
    PunctualTarget t;
    t.kind = light.kind;
    t.position = p.position;
    t.axis = p.direction;
    t.strength = std::max(0.0f, luminance(p.intensity));
    if (p.kind == PunctualKind::Spot) {
      const SpotCone cone = spotCone(p);
      t.cosInner = cone.cosInner;
      t.cosOuter = cone.cosOuter;
    }
    punctualTargets_.push_back(t);
  }
}

float LightSampler::directWeights(Vec3 reference, float* weights, size_t* reachingLights) const {
  // Triangles first (they come first in lights_): one branch-free loop over arrays, which
  // the compiler vectorizes; it runs at every next-event estimation.
  const TriangleTargets& t = triangleTargets_;
  const size_t triangles = t.strength.size();
  const float* __restrict x = t.x.data();
  const float* __restrict y = t.y.data();
  const float* __restrict z = t.z.data();
  const float* __restrict nx = t.nx.data();
  const float* __restrict ny = t.ny.data();
  const float* __restrict nz = t.nz.data();
  const float* __restrict strength = t.strength.data();
  const float* __restrict cap = t.cap.data();
  const float* __restrict doubleSided = t.doubleSided.data();
  float* __restrict out = weights;
  const float rx = reference.x, ry = reference.y, rz = reference.z;
  uint32_t reachingTriangles = 0;
  for (size_t i = 0; i < triangles; ++i) {
    const float dx = rx - x[i], dy = ry - y[i], dz = rz - z[i];
    const float side = nx[i] * dx + ny[i] * dy + nz[i] * dz;  // its sign holds for the whole plane
    // No branch before the division and the root, or the loop is not vectorized: the 1e-30
    // only keeps d2 = 0 finite (a point on the plane has side = 0 and so weight 0).
    const float d2 = dx * dx + dy * dy + dz * dz + 1e-30f;
    const float estimate = strength[i] * std::fabs(side) / (d2 * std::sqrt(d2));
    const float w = estimate < cap[i] ? estimate : cap[i];
    const float reaches = float(side > 0.0f) + float(side < 0.0f) * doubleSided[i];
    out[i] = w * reaches;
    reachingTriangles += uint32_t(out[i] > 0.0f);  // an integer sum: vectorized, exact
  }
  float sum = 0;  // in light order, after the vectorized loop
  for (size_t i = 0; i < triangles; ++i) sum += weights[i];
  size_t reaching = reachingTriangles;
  for (size_t k = 0; k < punctualTargets_.size(); ++k) {
    const PunctualTarget& p = punctualTargets_[k];
    float w = p.strength;  // directional: E
    if (p.kind != LightKind::Directional) {
      const Vec3 toReference = reference - p.position;
      const float d2 = lengthSquared(toReference);
      float falloff = 1.0f;
      if (p.kind == LightKind::Spot && d2 > 0.0f)
        falloff = spotFalloff(dot(p.axis, toReference) / std::sqrt(d2), p.cosInner, p.cosOuter);
      w = d2 > 0.0f ? p.strength * falloff / d2 : 0.0f;
    }
    weights[triangles + k] = std::isfinite(w) ? w : 0.0f;
    sum += weights[triangles + k];
    reaching += weights[triangles + k] > 0.0f;
  }
  *reachingLights = reaching;
  return sum;
}

float LightSampler::directProbability(float weight, float sum, size_t reaching) {
  // The estimate knows no visibility: a sun shining on the house outweighs a lamp a hundred
  // times even where the sun is shadowed, and there the lamp's rare samples are fireflies
  // (dust lit by a pendant lamp beside a sunbeam). A share spread evenly over the lights that
  // reach the point bounds every light's probability below by that share / their number.
  return weight > 0.0f ? (1.0f - kEvenShare) * weight / sum + kEvenShare / float(reaching) : 0.0f;
}

int LightSampler::chooseDirect(Vec3 reference, float u, float* probability) const {
  if (!weighted_) return chooseLight(u, probability);
  float weights[kMaxWeightedLights];
  size_t reaching = 0;
  const float sum = directWeights(reference, weights, &reaching);
  if (!(sum > 0.0f)) return -1;
  // The even share: the k-th light that reaches the point; the rest by weight, the last light
  // with weight taking what rounding leaves above the sum.
  const bool even = u < kEvenShare;
  const size_t k = std::min(reaching - 1, size_t(u / kEvenShare * float(reaching)));
  const float target = (u - kEvenShare) / (1.0f - kEvenShare) * sum;
  size_t chosen = 0, seen = 0;
  float below = 0;
  for (size_t i = 0; i < lights_.size(); ++i) {
    if (!(weights[i] > 0.0f)) continue;
    chosen = i;
    if (even ? seen++ == k : target < below + weights[i]) break;
    below += weights[i];
  }
  *probability = directProbability(weights[chosen], sum, reaching);
  return int(chosen);
}

float LightSampler::directSelectionProbability(uint32_t light, Vec3 reference) const {
  if (!weighted_) return probability_[light];
  float weights[kMaxWeightedLights];
  size_t reaching = 0;
  const float sum = directWeights(reference, weights, &reaching);
  return sum > 0.0f ? directProbability(weights[light], sum, reaching) : 0.0f;
}

float LightSampler::selectionProbability(uint32_t light) const { return probability_[light]; }

int LightSampler::chooseLight(float u, float* probability) const {
  if (lights_.empty()) return -1;
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
  const size_t i = std::min(size_t(it - cdf_.begin()), lights_.size() - 1);
  *probability = probability_[i];
  return int(i);
}

DirectLightSample LightSampler::sampleDirectFrom(uint32_t light, Vec3 reference, Vec2 uPoint) const {
  DirectLightSample s = lights_[light].kind == LightKind::Triangle ? sampleTriangle(light, reference, uPoint)
                                                                  : samplePunctual(light, reference);
  s.light = light;
  return s;
}

DirectLightSample LightSampler::sampleDirect(Vec3 reference, float uLight, Vec2 uPoint) const {
  float choice = 0;
  const int light = chooseDirect(reference, uLight, &choice);
  if (light < 0) return {};
  DirectLightSample s = sampleDirectFrom(uint32_t(light), reference, uPoint);
  s.pdf *= choice;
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
    s.direction =
        sampleSphericalTriangle(reference, vertex(triangle, 0), vertex(triangle, 1), vertex(triangle, 2), omega, uPoint);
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
  const float choice = directSelectionProbability(uint32_t(light), reference);
  if (!(choice > 0.0f)) return 0.0f;
  const double omega = subtendedSolidAngle(triangle, reference);
  if (omega > 0.0) return float(choice / omega);
  return choice * distanceSquared / (std::fabs(cosLight) * scene_->triangleArea(triangle));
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
