#include "path_tracer/path_tracer.h"

#include "materials/bsdf.h"
#include "core/sampling.h"
#include "core/pixel_sampler.h"

namespace twopass {

PathTracer::PathTracer(const RenderScene& scene, const LightSampler& lights, const PinholeCamera& camera,
                       const PathTracerSettings& settings)
    : scene_(scene), lights_(lights), camera_(camera), settings_(settings) {}


PathSample PathTracer::trace(int x, int y, uint32_t sampleIndex) const {
  const uint64_t pixel = uint64_t(y) * uint64_t(settings_.width) + uint64_t(x);
  PixelSampler sampler(settings_.seed, pixel, sampleIndex);
  const Vec2 film = sampler.next2D();
  Ray ray = camera_.generateRay(float(x) + film.x, float(y) + film.y);

  PathSample out;
  Rgb throughput(1.0f);
  float radianceScale = 1.0f;  // product of the eta^2 factors in throughput, for roulette
  bool afterSpecular = true;   // the camera is a "specular" vertex: emission counts fully
  float previousPdf = 0;
  Vec3 previousPosition;
  Rgb albedoTint(1.0f);
  bool albedoDone = false;

  for (int depth = 0;; ++depth) {
    ++out.rays;
    const std::optional<Hit> hit = scene_.intersect(ray);
    if (!hit) break;  // no environment light: the path escapes with nothing
    const SurfacePoint point = scene_.surfacePoint(ray, *hit);
    const Material& material = scene_.description().materials[point.material];
    const Vec3 wo = -normalize(ray.direction);
    if (depth == 0) {
      out.hitSomething = true;
      out.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
      out.depth = hit->t * length(ray.direction);
    }

    if (material.isEmissive()) {
      const Rgb emitted = lights_.emittedRadiance(point.triangle, wo);
      if (!isBlack(emitted)) {
        // After a diffuse bounce NEE could have produced this point too: weight by MIS.
        const float weight = afterSpecular ? 1.0f
                                           : powerHeuristic(previousPdf,
                                                            lights_.pdfDirect(point.triangle, previousPosition, point.position));
        out.radiance += throughput * emitted * weight;
      }
    }
    if (depth >= settings_.maxDepth) break;

    const Rgb baseColor = scene_.baseColor(point);
    const Bsdf bsdf(material.kind, baseColor, material.ior, point.shadingNormal, point.geometricNormal);
    if (!albedoDone && !bsdf.isSpecular()) {
      out.albedo = albedoTint * baseColor;
      albedoDone = true;
    }

    // Three stratified 2D sets per bounce: (light choice, lobe choice), light point and
    // direction, drawn even when unused so later dimensions keep their meaning.
    //
    // Next-event estimation samples the light from the offset origin the shadow ray really
    // starts at (the same point the reflected BSDF ray starts from), so both strategies see
    // the same geometry and their MIS weights sum to one even where offsets are large (far
    // from the world origin).
    const Vec2 uChoices = sampler.next2D();
    const float uLight = uChoices.x, uLobe = uChoices.y;
    const Vec2 uLightPoint = sampler.next2D();
    if (!bsdf.isSpecular() && lights_.lightCount() > 0) {
      const Vec3 origin = scene_.spawnRayOrigin(point, wo);
      const DirectLightSample light = lights_.sampleDirect(origin, uLight, uLightPoint);
      if (light.pdf > 0.0f && !isBlack(light.radiance)) {
        const Rgb f = bsdf.evaluate(wo, light.direction);
        if (!isBlack(f)) {
          ++out.rays;
          if (!scene_.occluded(shadowRayTowards(scene_, lights_, origin, light))) {
            const float weight = light.isDelta ? 1.0f : powerHeuristic(light.pdf, bsdf.pdf(wo, light.direction));
            out.radiance += throughput * f * light.radiance * (weight / light.pdf);
          }
        }
      }
    }

    const Vec2 uDirection = sampler.next2D();
    const std::optional<BsdfSample> scattered = bsdf.sample(wo, uLobe, uDirection, TransportMode::Radiance);
    if (!scattered) break;
    throughput *= scattered->weight;
    radianceScale *= scattered->radianceScale;
    if (scattered->specular && !albedoDone) albedoTint *= scattered->weight / scattered->radianceScale;
    afterSpecular = scattered->specular;
    previousPdf = scattered->pdf;
    ray = Ray{scene_.spawnRayOrigin(point, scattered->direction), scattered->direction};
    previousPosition = ray.origin;  // where NEE sampled from, for the MIS weight of a hit

    const float uRoulette = sampler.nextUnstratified1D();
    if (depth + 1 >= kRouletteStartDepth) {
      const float survival = throughputSurvival(throughput, radianceScale);
      if (!(uRoulette < survival)) break;
      throughput /= survival;
    }
    if (isBlack(throughput)) break;
  }
  return out;
}

}  // namespace twopass
