// Pass 2 in participating media (gather_tracer.h): the gathering points of a camera segment in
// a scattering medium and next-event estimation from points in media.
#include <algorithm>
#include <cmath>

#include "core/pixel_sampler.h"
#include "core/sampling.h"
#include "pass2_gather/gather_tracer.h"

namespace twopass {

Rgb GatherTracer::mediumNextEvent(Vec3 x, Vec3 wo, MediumIndex medium, const MediumStack& media, Vec2 uChoices,
                                  Vec2 uLightPoint, uint32_t* rays, const VolumeSources* links, float phaseShare) const {
  if (lights_.lightCount() == 0) return Rgb(0.0f);
  const DirectLightSample light = lights_.sampleDirect(x, uChoices.x, uLightPoint);
  if (!(light.pdf > 0.0f) || isBlack(light.radiance)) return Rgb(0.0f);
  const float phase = media_.model(medium).phase(wo, light.direction);
  if (!(phase > 0.0f)) return Rgb(0.0f);
  const Rgb visible = media_.transmittance(shadowRayTowards(scene_, lights_, x, light), media, *rays);
  if (isBlack(visible)) return Rgb(0.0f);
  // The gather from x reaches area lights too: by the phase function, or by the link mixture.
  float gather = phase;
  if (links && phaseShare < 1.0f) gather = mediumGatherPdf(*links, phaseShare, medium, x, wo, light);
  const float weight = light.isDelta ? 1.0f : powerHeuristic(light.pdf, gather);
  return visible * light.radiance * (phase * weight / light.pdf);
}

float GatherTracer::mediumGatherPdf(const VolumeSources& links, float phaseShare, MediumIndex medium, Vec3 x, Vec3 wo,
                                    const DirectLightSample& light) const {
  if (light.isDelta) return 0.0f;
  const Vec3 n = scene_.triangleNormal(lights_.lights()[light.light].index);
  return mixture_.volumeDirectionPdf(links, media_.model(medium), x, wo, light.direction, phaseShare,
                                     linkTargetOfLight(light),
                                     light.distance, std::fabs(dot(light.direction, n)));
}

bool GatherTracer::sampleMediumGather(Vec3 x, Vec3 wo, MediumIndex medium, const VolumeSources& links,
                                      float phaseShare, PixelSampler& sampler, Ray* ray, std::optional<Hit>* hit,
                                      float* weight, float* pdf, uint32_t* rays) const {
  const HomogeneousMediumModel& model = media_.model(medium);
  if (!(phaseShare < 1.0f)) {
    const Vec3 wi = model.samplePhase(wo, sampler.next2D(), pdf);  // weight phase / pdf = 1
    *ray = Ray{x, wi};
    ++*rays;
    *hit = scene_.intersect(*ray);
    *weight = 1.0f;
    return true;
  }
  const Vec2 uDirection = sampler.next2D();
  const float uTechnique = sampler.nextUnstratified1D(), uChoice = sampler.nextUnstratified1D();
  MediumDirectionSample d;
  if (!mixture_.sampleVolumeDirection(links, model, x, wo, phaseShare, uTechnique, uChoice, uDirection, &d))
    return false;
  *ray = Ray{x, d.direction};
  ++*rays;
  *hit = scene_.intersect(*ray);
  ElementId target;
  float distance = 0, absCos = 0;
  if (*hit) {
    const Vec3 n = scene_.triangleNormal((*hit)->triangle);
    target = mixture_.targetAt((*hit)->triangle, (*hit)->b1, (*hit)->b2, dot(d.direction, n) < 0.0f);
    distance = (*hit)->t;
    absCos = std::fabs(dot(d.direction, n));
  }
  if (d.fromLinks && !d.link.countsWith(target, distance)) return false;  // a hidden point
  *pdf = mixture_.volumeDirectionPdf(links, model, x, wo, d.direction, phaseShare, target, distance, absCos);
  if (!(*pdf > 0.0f) || !std::isfinite(*pdf)) return false;
  *weight = model.phase(wo, d.direction) / *pdf;
  return true;
}

Rgb GatherTracer::gatherAlongSegment(const Ray& ray, MediumSegment inside, MediumIndex medium, const PathStart& base,
                                     TraceContext& context) const {
  PixelSampler& sampler = context.sampler;
  const HomogeneousMedium& description = media_.medium(medium);
  const HomogeneousMediumModel& model = media_.model(medium);
  const Rgb sigmaT = description.sigmaT();
  const float length = inside.end - inside.begin;
  // Distances from the density of the mean extinction truncated to the segment, so that
  // thin segments are sampled nearly uniformly and thick ones near their start, where the
  // camera sees the medium; one stratum of [0, 1) per gathering point.
  const float rate = meanOf(sigmaT);
  const float segmentDepth = rate * length;
  const bool uniform = !(segmentDepth > 1e-4f);
  const float captured = uniform ? 1.0f : -std::expm1(-segmentDepth);  // 1 - exp(-depth)
  const int points = settings_.mediumPoints;
  const Vec3 wo = -ray.direction;
  Rgb light(0.0f);
  for (int k = 0; k < points; ++k) {
    const Vec2 uDistance = sampler.next2D();  // (distance, light choice)
    const Vec2 uLightPoint = sampler.next2D();
    const Vec2 uPhase = sampler.next2D();
    const float u = (float(k) + uDistance.x) / float(points);
    float t, pdf;
    if (uniform) {
      t = u * length;
      pdf = 1.0f / length;
    } else {
      t = std::min(-std::log1p(-u * captured) / rate, length);
      pdf = rate * std::exp(-rate * t) / captured;
    }
    if (!(pdf > 0.0f) || !std::isfinite(pdf)) continue;
    // T(t) sigma_s / (N p(t)): the point's share of the integral of T sigma_s L_s along the segment.
    const Rgb weight = model.transmittance(t) * description.sigmaS * (1.0f / (float(points) * pdf));
    const Vec3 x = ray.origin + ray.direction * (inside.begin + t);
    if (base.depth < settings_.maxDepth)
      light += weight * mediumNextEvent(x, wo, medium, base.media, Vec2{uDistance.y, 0.0f}, uLightPoint,
                                        &context.out.rays);
    if (base.depth + 1 > settings_.maxDepth || context.pendingCount >= kMaxPendingPaths) continue;
    float phasePdf = 0;
    const Vec3 wi = model.samplePhase(wo, uPhase, &phasePdf);  // weight phase / pdf = 1
    PathStart& gather = context.pending[context.pendingCount++];
    gather = base;
    gather.ray = Ray{x, wi};
    gather.throughput = base.throughput * weight;
    gather.previousPdf = phasePdf;
    gather.previousPosition = x;
    gather.depth = base.depth + 1;
    gather.diffuseVertices = base.diffuseVertices + 1;
    gather.afterSpecular = false;
  }
  return light;
}

}  // namespace twopass
