#include "pass2_gather/glass_light.h"

#include <algorithm>
#include <cmath>

#include "materials/bsdf.h"

namespace twopass {

namespace {

// Where the straight line origin + t direction (t > 0) crosses a triangle (Moller-Trumbore);
// nullopt when it does not.
std::optional<Vec3> crossing(Vec3 origin, Vec3 direction, Vec3 p0, Vec3 p1, Vec3 p2) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 h = cross(direction, e2);
  const float det = dot(e1, h);
  if (det == 0.0f) return std::nullopt;
  const float inv = 1.0f / det;
  const Vec3 s = origin - p0;
  const float u = dot(s, h) * inv;
  if (!(u >= 0.0f && u <= 1.0f)) return std::nullopt;
  const Vec3 q = cross(s, e1);
  const float v = dot(direction, q) * inv;
  if (!(v >= 0.0f && u + v <= 1.0f)) return std::nullopt;
  const float t = dot(e2, q) * inv;
  if (!(t > 0.0f)) return std::nullopt;
  return origin + direction * t;
}

}  // namespace

GlassLight::GlassLight(const RenderScene& scene, const LightSampler& lights) : scene_(scene), lights_(lights) {
  bool glass = false;
  for (const Material& m : scene.description().materials) glass = glass || m.kind == MaterialKind::Dielectric;
  size_t triangles = 0;
  for (const LightInfo& l : lights.lights()) triangles += l.kind == LightKind::Triangle ? 1 : 0;
  enabled_ = glass && triangles > 0 && lights.lightCount() <= LightSampler::kMaxWeightedLights;
}

bool GlassLight::isGlass(uint32_t triangle) const {
  return scene_.material(triangle).kind == MaterialKind::Dielectric;
}

float GlassLight::directionPdf(Vec3 origin, Vec3 direction) const {
  if (!enabled_) return 0.0f;
  const TriangleGeometry& g = scene_.description().geometry;
  float pdf = 0;
  for (const LightInfo& l : lights_.lights()) {
    if (l.kind != LightKind::Triangle) continue;
    const uint32_t* v = &g.indices[3 * size_t(l.index)];
    const std::optional<Vec3> q = crossing(origin, direction, g.positions[v[0]], g.positions[v[1]], g.positions[v[2]]);
    if (q) pdf += lights_.pdfDirect(l.index, origin, *q);
  }
  return pdf;
}

LightThroughGlass GlassLight::follow(const Ray& ray, const Hit& firstHit, int maxInterfaces, uint32_t* rays) const {
  LightThroughGlass out;
  maxInterfaces = std::min(maxInterfaces, kMaxInterfaces);
  Rgb transmittance(1.0f);
  float choice = 1.0f;
  Ray current = ray;
  Hit hit = firstHit;
  SpecularChain chain;
  for (int interfaces = 0;; ++interfaces) {
    const SurfacePoint point = scene_.surfacePoint(current, hit);
    const Material& material = scene_.description().materials[point.material];
    const Vec3 wo = -current.direction;
    if (interfaces > 0 && material.isEmissive()) {
      const Rgb emitted = lights_.emittedRadiance(point.triangle, wo);
      if (isBlack(emitted)) return out;
      out.radiance = transmittance * emitted;
      out.choiceProbability = choice;
      out.bent = chain.gatherOnly();
      return out;
    }
    if (material.kind != MaterialKind::Dielectric || interfaces >= maxInterfaces) return out;
    const Bsdf bsdf(material.kind, scene_.baseColor(point), material.ior, point.shadingNormal, point.geometricNormal);
    // uLobe = 1 always refracts (the lobe is reflection below F); F = 1 is total internal
    // reflection, where the refraction sample has probability 0.
    const std::optional<BsdfSample> s = bsdf.sample(wo, 1.0f, Vec2{0.0f, 0.0f}, TransportMode::Radiance);
    if (!s || !s->transmitted || !(s->pdf > 0.0f)) return out;
    // The sample's weight is the transmittance over its choice probability, (1 - F) / (1 - F).
    transmittance *= s->weight * s->pdf;
    choice *= s->pdf;
    chain.add(true, false, normalize(current.direction), normalize(s->direction));
    current = Ray{scene_.spawnRayOrigin(point, s->direction), s->direction};
    ++*rays;
    const std::optional<Hit> next = scene_.intersect(current);
    if (!next) return out;
    hit = *next;
  }
}

}  // namespace twopass
