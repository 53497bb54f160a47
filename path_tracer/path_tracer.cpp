#include "path_tracer/path_tracer.h"

#include <algorithm>

#include "core/pixel_sampler.h"
#include "core/sampling.h"
#include "materials/bsdf.h"

namespace twopass {
PathTracer::PathTracer(const RenderScene& scene, const LightSampler& lights, const PinholeCamera& camera,
                       const PathTracerSettings& settings)
    : scene_(scene), lights_(lights), camera_(camera), settings_(settings), media_(scene),
      cameraMedia_(media_.stackAt(camera.position())), mediumDirect_(scene, lights, media_) {}

template <bool kMedia>
PathSample PathTracer::traceWith(int x, int y, uint32_t sampleIndex) const {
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
  [[maybe_unused]] MediumStack media = cameraMedia_;
  [[maybe_unused]] bool volumePath = false;  // the first non-specular vertex was in a medium
  // Free flights draw distances from one channel's density for the whole path; the light it
  // finds is divided by the mean over channels of the product of their density ratios
  // (media/medium.h: MIS over channels for the whole path, weights bounded).
  [[maybe_unused]] int heroChannel = 0;
  [[maybe_unused]] Rgb channelPdfs(1.0f);
  if constexpr (kMedia) heroChannel = std::min(2, int(sampler.nextUnstratified1D() * 3.0f));
  const bool useNextEvent = settings_.lightStrategy != LightStrategy::ScatteringOnly;
  const bool useScatteringHits = settings_.lightStrategy != LightStrategy::NextEventOnly;

  const auto addLight = [&](Rgb light, bool fromMedium = false) {
    if constexpr (kMedia) {
      light /= meanOf(channelPdfs);
      if (volumePath || (fromMedium && !albedoDone)) out.volume += light;
    }
    out.radiance += light;
  };
  // Emission the path reaches: after a non-specular vertex, next-event estimation could have
  // produced this point too, so it is weighted by MIS.
  [[maybe_unused]] Collision previousCollision;  // the last vertex, when it was in a medium
  const auto addEmission = [&](const SurfacePoint& point, Vec3 wo) {
    const Rgb emitted = lights_.emittedRadiance(point.triangle, wo);
    if (isBlack(emitted)) return;
    float weight = 1.0f;
    if (!afterSpecular) {
      if (!useScatteringHits) return;
      if (useNextEvent) {
        const float lightPdf = lights_.pdfDirect(point.triangle, previousPosition, point.position);
        weight = powerHeuristic(previousPdf, lightPdf);
        if constexpr (kMedia) {
          if (previousCollision.view.medium != kVacuum)
            weight = mediumDirect_.phaseHitWeight(previousCollision.view, previousCollision.t, previousPdf, lightPdf);
        }
      }
    }
    addLight(throughput * emitted * weight);
  };
  const auto survivesRoulette = [&](int depth) {
    const float uRoulette = sampler.nextUnstratified1D();
    if (depth + 1 >= kRouletteStartDepth) {
      Rgb effective = throughput;
      if constexpr (kMedia) effective /= meanOf(channelPdfs);
      const float survival = throughputSurvival(effective, radianceScale);
      if (!(uRoulette < survival)) return false;
      throughput /= survival;
    }
    return !isBlack(throughput);
  };

  for (int depth = 0;; ++depth) {
    ++out.rays;
    std::optional<Hit> hit = scene_.intersect(ray);
    float travelled = 0;  // before `ray` began, along the camera ray (for the depth layer)
    if constexpr (kMedia) {
      // To the next visible surface: a free flight through the medium of each segment,
      // index-matched boundaries crossed as if absent. A collision makes a medium vertex.
      Collision collision;
      for (int crossing = 0;; ++crossing) {
        const MediumIndex medium = media.current();
        const float uFlight = sampler.next1D();
        const MediumSegment inside = media_.segment(medium, ray, hit ? hit->t : kInfinity);
        if (!inside.empty()) {
          const float length = inside.end - inside.begin;  // path directions are unit
          if (media_.absorbsOnly(medium)) {
            throughput *= media_.model(medium).transmittance(length);
          } else {
            // The segment's own direct-light strategies (forced distance, equiangular), from
            // the throughput and ratios before its free flight.
            const MediumSegmentView view = mediumDirect_.view(ray, inside, medium, channelPdfs, !albedoDone);
            const Vec2 uForced = sampler.next2D(), uForcedPoint = sampler.next2D();
            const Vec2 uEquiangular = sampler.next2D();
            if (useNextEvent && depth < settings_.maxDepth) {
              addLight(throughput * mediumDirect_.forced(view, uForced, uForcedPoint, media, useScatteringHits, out.rays),
                       true);
              addLight(throughput * mediumDirect_.equiangular(view, uEquiangular, media, out.rays), true);
            }
            const FreeFlight flight = media_.model(medium).sampleFreeFlight(length, uFlight, heroChannel);
            throughput *= flight.weight;
            channelPdfs *= flight.pdfRatio;
            if (flight.scattered) {
              const float t = inside.begin + flight.distance;
              collision = {view, t, ray.origin + ray.direction * t};
              travelled += t;
              break;
            }
          }
        }
        if (!hit || crossing == SceneMedia::kMaxCrossings) break;
        // A visible surface ends the walk (its point is made once, below).
        if (!scene_.material(hit->triangle).isIndexMatchedBoundary()) break;
        const SurfacePoint boundary = scene_.surfacePoint(ray, *hit);
        addEmission(boundary, -ray.direction);
        throughput *= scene_.baseColor(boundary);
        media_.cross(media, boundary, ray.direction);
        travelled += hit->t;
        ray = Ray{scene_.spawnRayOrigin(boundary, ray.direction), ray.direction};
        ++out.rays;
        hit = scene_.intersect(ray);
      }

      if (collision.view.medium != kVacuum) {
        if (depth == 0) {
          out.hitSomething = true;
          out.depth = travelled;
        }
        const Vec3 wo = -ray.direction;
        const HomogeneousMediumModel& model = media_.model(collision.view.medium);
        if (!albedoDone) {
          out.albedo = albedoTint * media_.medium(collision.view.medium).albedo();
          albedoDone = true;
          volumePath = true;
        }
        if (depth >= settings_.maxDepth) break;
        // The same three 2D sets per vertex as at a surface.
        const Vec2 uChoices = sampler.next2D();
        const Vec2 uLightPoint = sampler.next2D();
        if (useNextEvent && lights_.lightCount() > 0) {
          const DirectLightSample light = lights_.sampleDirect(collision.point, uChoices.x, uLightPoint);
          if (light.pdf > 0.0f && !isBlack(light.radiance)) {
            const float phase = model.phase(wo, light.direction);
            const Rgb visible =
                media_.transmittance(shadowRayTowards(scene_, lights_, collision.point, light), media, out.rays);
            if (!isBlack(visible)) {
              const float weight = mediumDirect_.nextEventWeight(collision.view, collision.t, light,
                                                                 useScatteringHits ? phase : 0.0f, false);
              addLight(throughput * visible * light.radiance * (phase * weight / light.pdf));
            }
          }
        }
        float pdf = 0;
        const Vec3 wi = model.samplePhase(wo, sampler.next2D(), &pdf);  // weight phase / pdf = 1
        afterSpecular = false;
        previousPdf = pdf;
        previousPosition = collision.point;
        previousCollision = collision;
        ray = Ray{collision.point, wi};
        if (!survivesRoulette(depth)) break;
        continue;
      }
    }
    if (!hit) break;  // no environment light: the path escapes with nothing
    const SurfacePoint point = scene_.surfacePoint(ray, *hit);
    const Material& material = scene_.description().materials[point.material];
    const Vec3 wo = -normalize(ray.direction);
    if (depth == 0) {
      out.hitSomething = true;
      out.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
      out.depth = travelled + hit->t * length(ray.direction);
    }

    if (material.isEmissive()) addEmission(point, wo);
    if (depth >= settings_.maxDepth) break;
    if constexpr (kMedia) previousCollision = Collision{};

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
    if (useNextEvent && !bsdf.isSpecular() && lights_.lightCount() > 0) {
      const Vec3 origin = scene_.spawnRayOrigin(point, wo);
      const DirectLightSample light = lights_.sampleDirect(origin, uLight, uLightPoint);
      if (light.pdf > 0.0f && !isBlack(light.radiance)) {
        const Rgb f = bsdf.evaluate(wo, light.direction);
        if (!isBlack(f)) {
          const Ray shadow = shadowRayTowards(scene_, lights_, origin, light);
          const auto weight = [&] {
            return light.isDelta || !useScatteringHits ? 1.0f : powerHeuristic(light.pdf, bsdf.pdf(wo, light.direction));
          };
          if constexpr (kMedia) {
            const Rgb visible = media_.transmittance(shadow, media, out.rays);
            if (!isBlack(visible)) addLight(throughput * f * visible * light.radiance * (weight() / light.pdf));
          } else {
            ++out.rays;
            if (!scene_.occluded(shadow)) out.radiance += throughput * f * light.radiance * (weight() / light.pdf);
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
    if constexpr (kMedia) {
      if (scattered->transmitted) media_.cross(media, point, scattered->direction);
    }
    ray = Ray{scene_.spawnRayOrigin(point, scattered->direction), scattered->direction};
    previousPosition = ray.origin;  // where NEE sampled from, for the MIS weight of a hit
    if (!survivesRoulette(depth)) break;
  }
  return out;
}

template PathSample PathTracer::traceWith<false>(int, int, uint32_t) const;
template PathSample PathTracer::traceWith<true>(int, int, uint32_t) const;

}  // namespace twopass
