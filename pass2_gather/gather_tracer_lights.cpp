// Pass 2's light through mirrors and glass, and final's unshot continuation (gather_tracer.h).
#include <algorithm>
#include <cmath>

#include "core/pixel_sampler.h"
#include "core/sampling.h"
#include "pass2_gather/gather_tracer.h"

namespace twopass {

Rgb GatherTracer::lightThroughMirror(const Bsdf& bsdf, Vec3 wo, Vec3 origin, const GatherSources& sources,
                                     const MirrorChoice& mirrors, PixelSampler& sampler, uint32_t* rays) const {
  // Drawn only where mirrors are in play, so images of scenes without them do not change.
  const float uMirror = sampler.nextUnstratified1D(), uLight = sampler.nextUnstratified1D();
  const Vec2 uPoint{sampler.nextUnstratified1D(), sampler.nextUnstratified1D()};
  const std::optional<MirrorLightSample> s = mirrorLight_.propose(mirrors, origin, uMirror, uLight, uPoint);
  if (!s) return Rgb(0.0f);
  const Rgb f = bsdf.evaluate(wo, s->direction);
  if (isBlack(f)) return Rgb(0.0f);
  const Rgb reflectance = mirrorLight_.reflectanceIfVisible(*s, origin, rays);
  if (isBlack(reflectance)) return Rgb(0.0f);
  // The gather reaches the same path with a ray whose first hit is the mirror patch's root.
  const Vec3 mirrorNormal = solution_.hierarchy.patches()[s->patch].normal;
  const float gather = gatherPdf(sources, bsdf.pdf(wo, s->direction), ElementId::make(ElementKind::Surface, s->patch),
                                 s->mirrorDistance, std::fabs(dot(mirrorNormal, s->direction)));
  return f * reflectance * s->light.radiance * (powerHeuristic(s->pdf, gather) / s->pdf);
}

Rgb GatherTracer::lightThroughGlass(const Bsdf& bsdf, Vec3 wo, Vec3 origin, const GatherSources& sources,
                                    const DirectLightSample& light, const Hit& glassHit, int maxInterfaces,
                                    bool bentStandsIn, uint32_t* rays) const {
  const LightThroughGlass through = glassLight_.follow(Ray{origin, light.direction}, glassHit, maxInterfaces, rays);
  if (isBlack(through.radiance) || (bentStandsIn && through.bent)) return Rgb(0.0f);
  const float pdf = glassLight_.directionPdf(origin, light.direction);
  if (!(pdf > 0.0f)) return Rgb(0.0f);
  // The gather's pdf of the same path: its direction (first hit: the glass patch's root, as
  // targetAt gives it) times its choices of refraction.
  const Vec3 glassNormal = scene_.triangleNormal(glassHit.triangle);
  const bool frontFace = dot(light.direction, glassNormal) < 0.0f;
  const ElementId target = mixture_.targetAt(glassHit.triangle, glassHit.b1, glassHit.b2, frontFace);
  const float gather = gatherPdf(sources, bsdf.pdf(wo, light.direction), target, glassHit.t,
                                 std::fabs(dot(glassNormal, light.direction))) *
                       through.choiceProbability;
  return bsdf.evaluate(wo, light.direction) * through.radiance * (powerHeuristic(pdf, gather) / pdf);
}

Rgb GatherTracer::unshotLight(const SurfacePoint& start, Vec3 startWo, Rgb throughput, PixelSampler& sampler,
                              uint32_t* rays) const {
  Rgb light(0.0f), weight(1.0f);
  float radianceScale = 1.0f;
  SurfacePoint point = start;
  Vec3 wo = startWo;
  const std::vector<Material>& materials = scene_.description().materials;
  const Material* material = &materials[point.material];
  for (int bounce = 0; bounce < settings_.maxDepth; ++bounce) {
    const Bsdf bsdf(material->kind, scene_.baseColor(point), material->ior, point.shadingNormal, point.geometricNormal);
    const float uLobe = sampler.nextUnstratified1D();
    const Vec2 uDirection{sampler.nextUnstratified1D(), sampler.nextUnstratified1D()};
    const std::optional<BsdfSample> s = bsdf.sample(wo, uLobe, uDirection, TransportMode::Radiance);
    if (!s) break;
    weight *= s->weight;
    radianceScale *= s->radianceScale;
    const Ray ray{scene_.spawnRayOrigin(point, s->direction), s->direction};
    ++*rays;
    const std::optional<Hit> hit = scene_.intersect(ray);
    if (!hit) break;
    point = scene_.surfacePoint(ray, *hit);
    wo = -normalize(ray.direction);
    material = &materials[point.material];
    if (material->kind == MaterialKind::Diffuse) {
      const ElementId leaf = mixture_.leafAt(point.triangle, hit->b1, hit->b2, point.frontFace);
      light += weight * solution_.unshotRadiosityOf(leaf) * kInvPi;
    }
    const float survival = throughputSurvival(throughput * weight, radianceScale);
    if (!(sampler.nextUnstratified1D() < survival)) break;
    weight /= survival;
    if (isBlack(weight)) break;
  }
  return light;
}

}  // namespace twopass
