#include "pass2_gather/gather_tracer.h"

#include <algorithm>
#include <cmath>

#include "materials/bsdf.h"
#include "core/sampling.h"
#include "core/pixel_sampler.h"
#include "pass1_solution/volume_march.h"

namespace twopass {

GatherTracer::GatherTracer(const RenderScene& scene, const LightSampler& lights, const GatherMixture& mixture,
                           const PinholeCamera& camera, const Pass2Settings& settings)
    : scene_(scene), lights_(lights), mixture_(mixture), solution_(mixture.solution()), camera_(camera),
      settings_(settings), mirrorLight_(scene, lights, mixture), glassLight_(scene, lights),
      media_(scene), cameraMedia_(media_.stackAt(camera.position())),
      glassLightOn_(settings.glassLight && glassLight_.enabled() && !media_.any()),
      mirrorLightOn_(settings.mirrorLight && !media_.any()),
      unshotContinuation_(settings.mode == GatherMode::Final
                              ? float(std::min(1.0, kUnshotGain * solution_.missingLightRatio()))
                              : 0.0f) {}

namespace {

// Barycentrics (b1, b2) of a point on a triangle (light samples carry only the position).
void barycentricsOf(const RenderScene& scene, uint32_t triangle, Vec3 p, float* b1, float* b2) {
  const TriangleGeometry& g = scene.description().geometry;
  const Vec3 p0 = g.positions[g.indices[3 * triangle]];
  const Vec3 e1 = g.positions[g.indices[3 * triangle + 1]] - p0, e2 = g.positions[g.indices[3 * triangle + 2]] - p0;
  const Vec3 d = p - p0;
  const float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2), d20 = dot(d, e1), d21 = dot(d, e2);
  const float denominator = d00 * d11 - d01 * d01;
  *b1 = std::clamp((d11 * d20 - d01 * d21) / denominator, 0.0f, 1.0f);
  *b2 = std::clamp((d00 * d21 - d01 * d20) / denominator, 0.0f, 1.0f - *b1);
}

}  // namespace

ElementId GatherTracer::linkTargetOfLight(const DirectLightSample& light) const {
  const uint32_t triangle = lights_.lights()[light.light].index;
  if (!mixture_.reflectsLight(triangle)) return {};
  float b1, b2;
  barycentricsOf(scene_, triangle, light.position, &b1, &b2);
  return mixture_.leafAt(triangle, b1, b2, dot(light.direction, scene_.triangleNormal(triangle)) < 0.0f);
}

float GatherTracer::gatherPdf(const GatherSources& sources, float bsdfPdf, ElementId hitLeaf, float distance,
                              float absCosHit) const {
  const float share = GatherMixture::bsdfShare(sources, settings_.alpha, settings_.adaptiveShare);
  if (share >= 1.0f) return bsdfPdf;
  const float link = mixture_.linkPdf(sources, hitLeaf, distance, absCosHit);
  return share * bsdfPdf + (1.0f - share) * link;
}

bool GatherTracer::isShortRay(ElementId leaf, float distance) const {
  const float elementSize = leaf.valid() ? std::sqrt(mixture_.areaOf(leaf)) : 0.0f;
  return distance < settings_.shortRayFactor * elementSize;
}

Rgb GatherTracer::firstPassRadianceAt(ElementId target, Vec2 leafSt) const {
  if (!onDiffusePatch(target)) return Rgb(0.0f);
  const Rgb reflected =
      mixture_.cornerValues() ? mixture_.smoothReflectedAt(target, leafSt) : mixture_.reflectedRadiosityOf(target);
  return reflected * kInvPi;
}

bool GatherTracer::sampleGather(const SurfacePoint& point, const Bsdf& bsdf, Vec3 wo, const GatherSources& sources,
                                float uTechnique, float uSourceChoice, Vec2 uDirection, GatherStep* step,
                                uint32_t* rays) const {
  const Vec3 origin = scene_.spawnRayOrigin(point, wo);
  const float share = GatherMixture::bsdfShare(sources, settings_.alpha, settings_.adaptiveShare);
  Vec3 direction, target;
  ElementId targetLeaf;
  const bool linkSample = !(uTechnique < share);
  if (!linkSample) {
    const std::optional<BsdfSample> s = bsdf.sample(wo, 0.0f, uDirection, TransportMode::Radiance);
    if (!s) return false;
    direction = s->direction;
  } else {
    const ElementId source = mixture_.pickSource(sources, (uTechnique - share) / (1.0f - share));
    if (!mixture_.samplePoint(source, uSourceChoice, uDirection, &target, &targetLeaf)) return false;
    const Vec3 toTarget = target - origin;
    const float d = length(toTarget);
    if (!(d > 0.0f)) return false;
    direction = toTarget / d;
  }
  const Rgb f = bsdf.evaluate(wo, direction);
  if (isBlack(f)) return false;  // below the surface: zero contribution
  step->next = Ray{scene_.spawnRayOrigin(point, direction), direction};
  ++*rays;
  const std::optional<Hit> hit = scene_.intersect(step->next);
  step->hit = hit;
  if (!hit) {
    // No environment light; but the media a ray leaves the scene through still scatter light
    // into it, which link samples (aimed at surfaces) do not reach.
    if (!media_.any() || linkSample) return false;
    step->target = {};
    step->pdf = gatherPdf(sources, bsdf.pdf(wo, direction), ElementId{}, 0.0f, 0.0f);
    if (!(step->pdf > 0.0f) || !std::isfinite(step->pdf)) return false;
    step->weight = f / step->pdf;
    return true;
  }
  // The first hit as the link pdf sees it: a diffuse leaf, or a mirror / glass patch root.
  // Found before the surface point is filled in, so that the fetch of its record (a cache
  // miss, read by the pdf below and by the next vertex) overlaps that work.
  const bool frontFace = dot(direction, scene_.triangleNormal(hit->triangle)) < 0.0f;
  step->target = mixture_.targetAt(hit->triangle, hit->b1, hit->b2, frontFace, &step->targetSt);
  mixture_.prefetch(step->target);
  step->point = scene_.surfacePoint(step->next, *hit);
  if (linkSample) {
    // The link sample is the point `target` in `targetLeaf`: if anything else is hit
    // first, the sample is a hidden point and contributes nothing (gather_mixture.h).
    const float expected = length(target - step->next.origin);
    if (!(std::fabs(hit->t - expected) <= 1e-3f * expected + 1e-6f) || !(step->target == targetLeaf)) return false;
  }
  step->pdf = gatherPdf(sources, bsdf.pdf(wo, direction), step->target, hit->t,
                        std::fabs(dot(step->point.geometricNormal, direction)));
  if (!(step->pdf > 0.0f) || !std::isfinite(step->pdf)) return false;
  mixture_.prefetchChain(step->target);  // the next gathering point's mixture
  step->weight = f / step->pdf;
  return true;
}

template <bool kMedia>
GatherSample GatherTracer::traceWith(int x, int y, uint32_t sampleIndex) const {
  const uint64_t pixel = uint64_t(y) * uint64_t(settings_.width) + uint64_t(x);
  PixelSampler sampler(settings_.seed, pixel, sampleIndex);
  const Vec2 film = sampler.next2D();
  GatherSample out;
  std::array<PathStart, kMedia ? kMaxPendingPaths : 0> pending;
  TraceContext context(out, sampler, pending.data());
  PathStart camera;
  camera.ray = camera_.generateRay(float(x) + film.x, float(y) + film.y);
  if constexpr (kMedia) camera.media = cameraMedia_;
  tracePath<kMedia>(camera, context);
  // The gather paths of the camera path's points in media, and theirs in turn.
  while (context.pendingCount > 0) {
    const PathStart next = context.pending[--context.pendingCount];
    tracePath<kMedia>(next, context);
  }
  return out;
}

template <bool kMedia>
void GatherTracer::tracePath(const PathStart& start, TraceContext& context) const {
  GatherSample& out = context.out;
  PixelSampler& sampler = context.sampler;
  Ray ray = start.ray;
  ++out.rays;
  std::optional<Hit> hit = scene_.intersect(ray);
  Rgb throughput = start.throughput;
  float radianceScale = 1.0f;  // product of the eta^2 factors in throughput, for roulette
  bool afterSpecular = start.afterSpecular;  // the camera is a "specular" vertex: emission counts fully
  float previousPdf = start.previousPdf;     // mixture pdf of the last gather direction
  Vec3 previousPosition = start.previousPosition;
  Rgb albedoTint(1.0f);
  int diffuseVertices = start.diffuseVertices;  // gathering points passed so far
  float distanceSinceDiffuse = 0;  // along the path since the last gathering point
  [[maybe_unused]] MediumStack media = start.media;
  auto addLight = [&](Rgb value, bool direct) {
    out.radiance += value;
    (direct ? out.direct : out.indirect) += value;
  };

  GatherSources sources;  // the link mixture of the current gathering point
  LinkStandIns standIns;  // final mode, first gathering point: links standing in for light
  bool reflectedStoodIn = false;
  float& pixelEstimate = context.pixelEstimate;
  std::optional<SurfacePoint> known;  // the hit's surface point when the gather computed it
  ElementId knownTarget;              // and its targetAt (the leaf, on a diffuse surface)
  Vec2 knownSt;                       // the hit's local coordinates in knownTarget
  MirrorChoice mirrors;               // the mirrors of the last gathering point's links
  SpecularChain chain;                // specular vertices since the last gathering point
  uint32_t mirrorOnPath = kNoIndex;   // their planar mirror patch, if there was exactly one
  bool causticsStoodIn = false;       // final: the first gathering point's caustic links stand in
  // For the glass light's MIS: the last gathering point's light-sampling origin and gather
  // direction, and the product of the refraction choices since (0 once anything else happened).
  Vec3 lightOrigin, gatherDirection;
  float glassChoice = 0;
  for (int depth = start.depth;; ++depth) {
    if constexpr (kMedia) {
      // Through the media to the next visible surface (or out of the scene); index-matched
      // boundaries crossed as if absent. A free flight of guided may end in a collision.
      bool collided = false;
      for (int crossing = 0;; ++crossing) {
        const MediumIndex medium = media.current();
        const MediumSegment inside = media_.segment(medium, ray, hit ? hit->t : kInfinity);
        if (!inside.empty()) {
          const float length = inside.end - inside.begin;  // directions are unit
          if (media_.absorbsOnly(medium)) {
            throughput *= media_.model(medium).transmittance(length);
          } else if (diffuseVertices == 0 && context.pendingCount + settings_.mediumPoints <= kMaxPendingPaths) {
            PathStart base;
            base.throughput = throughput;
            base.depth = depth;
            base.diffuseVertices = diffuseVertices;
            base.media = media;
            addLight(throughput * gatherAlongSegment(ray, inside, medium, base, context), true);
            throughput *= media_.model(medium).transmittance(length);
          } else if (settings_.mode == GatherMode::Final) {
            const MediumMarch march = marchThroughVolumeElements(solution_, media_, medium, ray, inside);
            addLight(throughput * march.inScattered, false);
            throughput *= march.transmittance;
          } else {
            // One free flight, its distance from a fresh hero channel: one-sample MIS over the
            // channels per flight (media/medium.h).
            const float uHero = sampler.nextUnstratified1D(), uFlight = sampler.nextUnstratified1D();
            const FreeFlight flight =
                media_.model(medium).sampleFreeFlight(length, uFlight, std::min(2, int(uHero * 3.0f)));
            throughput *= flight.weight / meanOf(flight.pdfRatio);
            if (flight.scattered) {
              const Vec3 x = ray.origin + ray.direction * (inside.begin + flight.distance);
              const Vec3 wo = -ray.direction;
              VolumeSources links;
              float phaseShare = 1.0f;
              if (settings_.mediumPhaseShare < 1.0f) {
                mixture_.volumeSourcesAt(mixture_.volumeLeafAt(medium, x), links);
                phaseShare = GatherMixture::phaseShare(links, settings_.mediumPhaseShare, false);
              }
              if (depth < settings_.maxDepth) {
                const Vec2 uChoices = sampler.next2D(), uLightPoint = sampler.next2D();
                addLight(throughput * mediumNextEvent(x, wo, medium, media, uChoices, uLightPoint, &out.rays, &links,
                                                      phaseShare),
                         diffuseVertices == 0);
              }
              float pdf = 0, weight = 1;
              // A zero sample ends the path (the black throughput below).
              if (!sampleMediumGather(x, wo, medium, links, phaseShare, sampler, &ray, &hit, &weight, &pdf, &out.rays))
                weight = 0.0f;
              throughput *= weight;
              afterSpecular = false;
              previousPdf = pdf;
              previousPosition = x;
              distanceSinceDiffuse = 0;
              chain = {};
              mirrorOnPath = kNoIndex;
              glassChoice = 0;
              ++diffuseVertices;
              known.reset();
              collided = true;
              break;
            }
          }
        }
        if (!hit || crossing == SceneMedia::kMaxCrossings) break;
        if (!scene_.material(hit->triangle).isIndexMatchedBoundary()) break;
        const SurfacePoint boundary = scene_.surfacePoint(ray, *hit);
        throughput *= scene_.baseColor(boundary);
        media_.cross(media, boundary, ray.direction);
        distanceSinceDiffuse += hit->t;
        ray = Ray{scene_.spawnRayOrigin(boundary, ray.direction), ray.direction};
        ++out.rays;
        hit = scene_.intersect(ray);
        known.reset();
      }
      if (collided) {
        if (depth + 1 >= kRouletteStartDepth) {
          const float survival = throughputSurvival(throughput, radianceScale);
          if (!(sampler.nextUnstratified1D() < survival)) break;
          throughput /= survival;
        }
        if (depth >= settings_.maxDepth || isBlack(throughput)) break;
        continue;
      }
    }
    if (!hit) break;  // no environment light
    float expectedContribution = -1;  // >= 0: guided roulette applies at this step
    Rgb rouletteControl(0.0f);        // pass 1's estimate of the light the path would add
    const SurfacePoint point = known ? *known : scene_.surfacePoint(ray, *hit);
    const Material& material = scene_.description().materials[point.material];
    const Vec3 wo = -normalize(ray.direction);
    distanceSinceDiffuse += hit->t * length(ray.direction);
    if (depth == 0) {
      out.hitSomething = true;
      out.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
      out.depth = distanceSinceDiffuse;
    }

    if (material.isEmissive()) {
      const Rgb emitted = lights_.emittedRadiance(point.triangle, wo);
      if (!isBlack(emitted)) {
        // After a gather NEE could have produced this point too: MIS against the mixture.
        float weight = 1.0f;
        if (!afterSpecular) {
          weight = powerHeuristic(previousPdf, lights_.pdfDirect(point.triangle, previousPosition, point.position));
        } else if (diffuseVertices > 0 && chain.vertices() == 1 && mirrorOnPath != kNoIndex) {
          // One planar mirror since the gathering point: the mirror light could have found it.
          weight = powerHeuristic(previousPdf, mirrorLight_.pdf(mirrors, mirrorOnPath, previousPosition,
                                                                point.triangle, point.position));
        } else if (glassLightOn_ && diffuseVertices > 0 && glassChoice > 0.0f &&
                   chain.vertices() <= GlassLight::kMaxInterfaces) {
          // Only refractions since the gathering point: the glass light could have found it.
          weight = powerHeuristic(previousPdf * glassChoice, glassLight_.directionPdf(lightOrigin, gatherDirection));
        }
        // Light that the first gathering point's caustic links stand in for counts there only.
        if (causticsStoodIn && afterSpecular && diffuseVertices == 1 && chain.gatherOnly()) weight = 0.0f;
        if (weight > 0.0f) addLight(throughput * emitted * weight, diffuseVertices <= 1);
      }
    }
    // The gather ray hit a source whose light stands in by its links: only its emission counts.
    if (reflectedStoodIn) break;
    if (depth >= settings_.maxDepth) break;

    const Rgb baseColor = scene_.baseColor(point);
    const Bsdf bsdf(material.kind, baseColor, material.ior, point.shadingNormal, point.geometricNormal);
    const bool diffuse = !bsdf.isSpecular();
    // A target on a diffuse patch is the leafAt of the point (mirror / glass targets are not).
    Vec2 leafSt = knownSt;
    const ElementId leaf = !diffuse ? ElementId{}
                           : known ? (onDiffusePatch(knownTarget) ? knownTarget : ElementId{})
                                   : mixture_.leafAt(point.triangle, hit->b1, hit->b2, point.frontFace, &leafSt);
    known.reset();
    if (diffuse && diffuseVertices == 0) {
      out.albedo = albedoTint * baseColor;
      out.firstPass = throughput * mixture_.radiosityOf(leaf) * kInvPi;
      pixelEstimate = luminance(out.firstPass);
    }
    if (diffuse && diffuseVertices > 0 && settings_.mode == GatherMode::Final) {
      if (!isShortRay(leaf, distanceSinceDiffuse)) {
        // Emission was counted above (MIS with NEE); the element's reflected light is the rest.
        addLight(throughput * firstPassRadianceAt(leaf, leafSt), false);
        if (unshotContinuation_ > 0.0f && sampler.nextUnstratified1D() < unshotContinuation_)
          addLight(throughput * unshotLight(point, wo, throughput, sampler, &out.rays) / unshotContinuation_, false);
        break;
      }
    }

    // Three stratified 2D sets per vertex, drawn even when unused so later dimensions keep
    // their meaning: (light choice, lobe or technique choice), light point, direction/point.
    const Vec2 uChoices = sampler.next2D();
    const Vec2 uLightPoint = sampler.next2D();
    const Vec2 uDirection = sampler.next2D();
    // Which leaf of a link's source holds the point: no stratification needed.
    const float uSourceChoice = sampler.nextUnstratified1D();

    if (diffuse) {
      mixture_.sourcesAt(leaf, sources);
      const bool standInsHere =
          settings_.mode == GatherMode::Final && diffuseVertices == 0 && settings_.linkStandInSolidAngle > 0;
      if (standInsHere) {
        const Vec3 facing = dot(point.geometricNormal, wo) >= 0 ? point.geometricNormal : -point.geometricNormal;
        mixture_.standInsAt(sources, point.position, facing, settings_.linkStandInSolidAngle, standIns);
        addLight(throughput * baseColor * kInvPi * standIns.irradiance, false);
      }
      if (settings_.mode == GatherMode::Final && diffuseVertices == 0 && settings_.causticStandIn &&
          mixture_.hasCausticLinks()) {
        const Rgb caustic = mixture_.causticIrradianceAt(sources);
        causticsStoodIn = luminance(caustic) <= settings_.causticStandInMaxShare * mixture_.irradianceOf(leaf);
        if (causticsStoodIn) addLight(throughput * baseColor * kInvPi * caustic, true);
      }
      const Vec3 origin = scene_.spawnRayOrigin(point, wo);
      if (lights_.lightCount() > 0) {
        const DirectLightSample light = lights_.sampleDirect(origin, uChoices.x, uLightPoint);
        if (light.pdf > 0.0f && !isBlack(light.radiance)) {
          const Rgb f = bsdf.evaluate(wo, light.direction);
          if (!isBlack(f)) {
            ++out.rays;
            const Ray shadow = shadowRayTowards(scene_, lights_, origin, light);
            // Where light can go on through glass, one closest-hit query says both whether the
            // ray is blocked and by what; elsewhere the cheaper any-hit query.
            const bool throughGlass = glassLightOn_ && !light.isDelta;
            const std::optional<Hit> blocker = throughGlass ? scene_.intersect(shadow) : std::nullopt;
            Rgb visible(1.0f);
            bool blocked;
            if constexpr (kMedia) {
              visible = media_.transmittance(shadow, media, out.rays);
              blocked = isBlack(visible);
            } else {
              blocked = throughGlass ? blocker.has_value() : scene_.occluded(shadow);
            }
            // k refractions put the emitter at depth + k + 1, which the gather reaches only
            // within maxDepth.
            const int interfacesLeft = settings_.maxDepth - depth - 1;
            if (blocker && interfacesLeft > 0 && glassLight_.isGlass(blocker->triangle)) {
              Hit first = *blocker;
              first.t *= length(shadow.direction);  // along the unit direction
              addLight(throughput *
                           lightThroughGlass(bsdf, wo, origin, sources, light, first, interfacesLeft,
                                             causticsStoodIn && diffuseVertices == 0, &out.rays),
                       diffuseVertices == 0);
            }
            if (!blocked) {
              float weight = 1.0f;
              if (!light.isDelta) {
                const uint32_t triangle = lights_.lights()[light.light].index;
                const Vec3 n = scene_.triangleNormal(triangle);
                const ElementId lightLeaf = linkTargetOfLight(light);
                const float mixturePdf = gatherPdf(sources, bsdf.pdf(wo, light.direction), lightLeaf, light.distance,
                                                   std::fabs(dot(light.direction, n)));
                weight = powerHeuristic(light.pdf, mixturePdf);
              }
              addLight(throughput * f * visible * light.radiance * (weight / light.pdf), diffuseVertices == 0);
            }
          }
        }
      }

      mirrors.count = 0;
      // Its paths end at depth + 2 (mirror, emitter), where the gather must be able to go too.
      if (mirrorLightOn_ && lights_.lightCount() > 0 && depth + 2 <= settings_.maxDepth) {
        mirrorLight_.choicesAt(sources, settings_.mirrorLightFullShare, mirrors);
        if (mirrors.count > 0)
          addLight(throughput * lightThroughMirror(bsdf, wo, origin, sources, mirrors, sampler, &out.rays),
                   diffuseVertices == 0);
      }

      // The gather direction: one sample of the mixture.
      GatherStep step;
      if (!sampleGather(point, bsdf, wo, sources, uChoices.y, uSourceChoice, uDirection, &step, &out.rays)) break;
      const Ray& next = step.next;
      const std::optional<Hit>& nextHit = step.hit;
      const SurfacePoint& nextPoint = step.point;
      const ElementId nextLeaf = step.target;
      reflectedStoodIn = standInsHere && mixture_.inStandIn(standIns, nextLeaf);
      const float pdf = step.pdf;
      throughput *= step.weight;
      // Pass-1 roulette where the path goes on from a diffuse hit: always in guided mode, and
      // in final mode after short rays (a long one just reads the element: nothing to save).
      if (onDiffusePatch(nextLeaf) &&
          (settings_.mode == GatherMode::Guided ||
           isShortRay(nextLeaf, nextHit->t))) {
        expectedContribution = luminance(throughput * mixture_.radiosityOf(nextLeaf)) * kInvPi;
        if (settings_.rouletteControlVariate)
          rouletteControl = throughput * mixture_.reflectedRadiosityOf(nextLeaf) * kInvPi;  // flat: see settings
      }
      afterSpecular = false;
      lightOrigin = origin;
      gatherDirection = next.direction;
      glassChoice = 1.0f;
      previousPdf = pdf;
      previousPosition = next.origin;
      distanceSinceDiffuse = 0;
      chain = {};
      mirrorOnPath = kNoIndex;
      ++diffuseVertices;
      ray = next;
      hit = nextHit;
      if (hit) known = nextPoint;
      knownTarget = nextLeaf;
      knownSt = step.targetSt;
    } else {
      const std::optional<BsdfSample> s = bsdf.sample(wo, uChoices.y, uDirection, TransportMode::Radiance);
      if (!s) break;
      mirrorOnPath = diffuseVertices > 0 && chain.vertices() == 0 ? mirrorLight_.planarMirrorPatch(point) : kNoIndex;
      if (diffuseVertices > 0)
        chain.add(material.kind == MaterialKind::Dielectric && s->transmitted, mirrorOnPath != kNoIndex, -wo,
                  normalize(s->direction));
      glassChoice = material.kind == MaterialKind::Dielectric && s->transmitted ? glassChoice * s->pdf : 0.0f;
      throughput *= s->weight;
      radianceScale *= s->radianceScale;
      if (diffuseVertices == 0) albedoTint *= s->weight / s->radianceScale;
      if constexpr (kMedia) {
        if (s->transmitted) media_.cross(media, point, s->direction);
      }
      afterSpecular = true;
      ray = Ray{scene_.spawnRayOrigin(point, s->direction), s->direction};
      ++out.rays;
      hit = scene_.intersect(ray);
    }

    const float uRoulette = sampler.nextUnstratified1D();
    if (expectedContribution >= 0.0f && pixelEstimate > 0.0f) {
      // Guided: roulette by what the path is expected to add (throughput x pass-1 radiosity
      // of the point it reached) against what pass 1 expects of the whole pixel, the
      // adjoint-driven roulette of Vorba and Krivanek (2016) with pass 1 as the adjoint:
      // paths that matter survive, paths that cannot change the pixel end early.
      const float adjoint = std::clamp(expectedContribution / (kRouletteWindow * pixelEstimate), kMinimumSurvival, 1.0f);
      const float byThroughput = throughputSurvival(throughput, radianceScale);
      // Never below the usual throughput roulette: where pass 1 is poor (few particles) its
      // estimates would otherwise end paths that matter and weight the survivors by 10.
      const float survival = std::max(adjoint, byThroughput);
      if (!(uRoulette < survival)) {
        addLight(rouletteControl, false);
        break;
      }
      if (survival < 1.0f) {
        // With pass 1's estimate C of the light X the path would add from here, the estimate
        // is C + (X - C) / survival: C always, the difference by roulette (unbiased for any C).
        addLight(rouletteControl * (1.0f - 1.0f / survival), false);
        throughput /= survival;
      }
    } else if (depth + 1 >= kRouletteStartDepth) {
      const float survival = throughputSurvival(throughput, radianceScale);
      if (!(uRoulette < survival)) break;
      throughput /= survival;
    }
    if (isBlack(throughput)) break;
  }
}

template GatherSample GatherTracer::traceWith<false>(int, int, uint32_t) const;
template GatherSample GatherTracer::traceWith<true>(int, int, uint32_t) const;

}  // namespace twopass
