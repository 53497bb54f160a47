#include "pass1_hmcr/particle_tracer.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "materials/bsdf.h"
#include "core/sampling.h"
#include "pass1_hmcr/active_sets.h"
#include "pass1_hmcr/occluder_split.h"
#include "pass1_hmcr/particle_media.h"
#include "pass1_solution/link_store.h"
#include "pass1_solution/volume_elements.h"
#include "pass1_solution/specular_chain.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

// One level of a hierarchy the oracle can stand on: a cluster or a surface element.
float minArea(const IterationContext& ctx) { return ctx.minArea; }

struct Level {
  ElementId id;
  float area = 0;
  float radiosityLuminance = 0;  // source side: luminance of the shot radiosity (area average)
};

// The source's chain from the top cluster down to the shooting leaf (front sides go up
// through the clusters; back sides stop at their root).
int sourceChain(const IterationContext& ctx, uint32_t leaf, Level* out, int capacity) {
  const ElementHierarchy& h = *ctx.hierarchy;
  Level reversed[96];
  int n = 0;
  uint32_t e = leaf;
  while (n < 96) {
    const SurfaceElement& element = h.elements()[e];
    reversed[n++] = {ElementId::make(ElementKind::Surface, e), element.area, luminance((*ctx.elementRadiosity)[e])};
    if (element.parent == kNoIndex) break;
    e = element.parent;
  }
  const SurfaceElement& root = h.elements()[e];
  if (!root.backSide && ctx.settings->useClusters)
    for (uint32_t c = h.clusterOfPatch(root.patch); c != kNoIndex && n < 96; c = h.clusters()[c].parent)
      reversed[n++] = {ElementId::make(ElementKind::Cluster, c), h.clusters()[c].area,
                       luminance((*ctx.clusterRadiosity)[c])};
  const int count = std::min(n, capacity);
  for (int k = 0; k < count; ++k) out[k] = reversed[n - 1 - k];
  return count;
}

}  // namespace

ParticleRecord traceParticle(const IterationContext& ctx, uint64_t particle) {
  const ElementHierarchy& h = *ctx.hierarchy;
  const RenderScene& scene = *ctx.scene;
  const Pass1Settings& settings = *ctx.settings;
  RandomStream rng(settings.seed, ctx.iteration, particle);
  ParticleRecord record;

  // Systematic sampling: particle j takes the source whose cumulative interval holds
  // (j + offset) / N of the total weight, so every source with p N >= 1 shoots.
  const double position = (double(particle) + ctx.systematicOffset) / double(ctx.particleCount) * ctx.totalWeight;
  const std::vector<ShootingSource>& sources = *ctx.sources;
  auto it = std::upper_bound(sources.begin(), sources.end(), position,
                             [](double p, const ShootingSource& s) { return p < s.cumulativeWeight; });
  if (it == sources.end()) it = sources.end() - 1;
  const ShootingSource& source = *it;
  const float particleShare = float(ctx.totalWeight / double(ctx.particleCount));

  Ray ray;
  Rgb power;
  SourceModel model;
  float sourceCosine = 1;
  ElementId sourceId = source.id;
  // The media the particle is in (only read when the scene has any).
  MediumStack media(scene.description().sceneMedium);
  if (source.id.kind() == ElementKind::Volume) {
    const uint32_t element = source.id.index();
    ray.origin = volumeSourcePoint(ctx, element, rng, media, record.rays);
    // Re-emission by the phase function about the mean direction m of the light the element
    // received, with asymmetry g |m|: the first moment of the scattered light exactly
    // (isotropic for g = 0, or where the light came from every side; bench/MEDIA.md).
    const Vec3 flow = ctx.volumeFlow ? (*ctx.volumeFlow)[element] : Vec3(0.0f);
    const float flowLength = length(flow);
    const float g = ctx.media->medium(ctx.volumes->elements()[element].medium).g * std::min(flowLength, 1.0f);
    if (flowLength > 1e-6f && g != 0.0f) {
      float pdf = 0;
      ray.direction = sampleHenyeyGreenstein(-(flow / flowLength), g, rng.next2D(), &pdf);
    } else {
      ray.direction = sampleUniformSphere(rng.next2D());
    }
    power = source.radiosity * (particleShare / std::max(sumComponents(source.radiosity), 1e-30f));
    // The oracle sees the whole medium's unshot light (its root), as a surface source's chain
    // reaches up to its clusters: one small element's power alone would put every deposit at
    // the top of the receiver's tree, where the deposit mix spreads it like the direct light
    // (the fogged Cornell box's ceiling 25% too bright, bench/MEDIA.md).
    uint32_t root = element;
    while (ctx.volumes->elements()[root].parent != kNoIndex) root = ctx.volumes->elements()[root].parent;
    model.kind = SourceModel::Volume;
    model.radianceScale = luminance((*ctx.volumeUnshot)[root]) * 0.25f * kInvPi;
    model.area = std::pow(ctx.volumes->elements()[root].volume(), 2.0f / 3.0f);
  } else if (source.id.kind() == ElementKind::Light) {
    const LightInfo& light = ctx.lights->lights()[source.id.index()];
    const Vec2 uPosition = rng.next2D(), uDirection = rng.next2D();
    const EmissionSample emission = ctx.lights->sampleEmissionFrom(source.id.index(), uPosition, uDirection);
    power = emission.power * (particleShare / std::max(sumComponents(light.power), 1e-30f));
    ray.origin = emission.position;
    ray.direction = emission.direction;
    if (ctx.media) media = (*ctx.lightStacks)[source.id.index()];
    const PunctualLight& punctual = scene.description().lights[light.index];
    if (light.kind == LightKind::Directional) {
      model.kind = SourceModel::Directional;
      model.radianceScale = luminance(punctual.intensity);
    } else {
      model.kind = SourceModel::Point;
      float falloff = 1;
      if (light.kind == LightKind::Spot)
        falloff = LightSampler::spotFalloff(dot(emission.direction, punctual.direction),
                                            std::cos(punctual.innerConeAngle), std::cos(punctual.outerConeAngle));
      model.radianceScale = luminance(punctual.intensity) * falloff;
    }
  } else {
    const uint32_t leaf = source.id.index();
    const SurfaceElement& element = h.elements()[leaf];
    if (ctx.patchStacks) media = (*ctx.patchStacks)[2 * size_t(element.patch) + (element.backSide ? 1 : 0)];
    const Patch& sourcePatch = h.patches()[element.patch];
    auto samplePoint = [&] {
      Vec2 st = rng.next2D();
      if (!sourcePatch.isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
      return h.elementPoint(leaf, st);
    };
    Vec3 start = samplePoint();
    // A leaf that geometry crosses (a minimum-area element at the foot of a wall) was lit on
    // one side only: start where its first deposit landed can be seen, uniform over that part
    // (rejection), so no particle leaves from under the wall into the room behind it.
    const Vec2 anchor = ctx.occluderAnchors ? (*ctx.occluderAnchors)[leaf] : Vec2{NAN, NAN};
    if (element.occluderState == kOccluderCrossed && !std::isnan(anchor.x)) {
      const Vec3 anchorPoint = sourcePatch.origin + sourcePatch.edge1 * anchor.x + sourcePatch.edge2 * anchor.y;
      constexpr int kTries = 8;
      for (int attempt = 0;; ++attempt) {
        ++record.rays;
        if (!liftedSegmentBlocked(scene, h, leaf, start, anchorPoint)) break;
        if (attempt + 1 == kTries) {
          start = anchorPoint;
          break;
        }
        start = samplePoint();
      }
    }
    const Vec3 sourceNormal = h.elementNormal(leaf);
    const Vec3 local = sampleCosineHemisphere(rng.next2D());
    ray.direction = normalize(Frame(sourceNormal).toWorld(local));
    ray.origin = offsetRayOrigin(start, sourceNormal, ray.direction);
    power = source.radiosity * (particleShare / std::max(sumComponents(source.radiosity), 1e-30f));
    model.kind = SourceModel::Area;
    model.area = element.area;
    model.radianceScale = luminance(source.radiosity) * std::max(local.z, 0.0f);
    sourceCosine = std::max(local.z, 0.0f);
  }
  const float initialLuminance = std::max(luminance(power), 1e-30f);

  float pathLength = 0;
  // The mirror or glass patch the particle left last: what the receiver sees the light come from.
  uint32_t lastSpecularPatch = kNoIndex;
  SpecularChain chain;
  for (int depth = 0;; ++depth) {
    std::optional<Hit> hit;
    if (ctx.media) {
      const MediumFlight flight = flyThroughMedia(scene, *ctx.media, ray, media, power, rng, record);
      if (flight.throughMedium) record.flags |= kLinkMedium;
      if (flight.collided) {
        // Scattered: the volume element the oracle picks receives it (linked from the source
        // the particle left, or the mirror / glass it came through).
        if (isBlack(power)) return record;
        MediumFlight atCollision = flight;
        atCollision.distance += pathLength;
        record.volumeRoot = ctx.volumes->rootOf(flight.medium);
        record.point = flight.point;
        record.direction = ray.direction;
        record.power = power;
        record.depth = uint8_t(volumeReceiverDepth(ctx, model, atCollision, initialLuminance));
        record.source = (record.flags & kLinkSpecular) && lastSpecularPatch != kNoIndex
                            ? ElementId::make(ElementKind::Surface, lastSpecularPatch)
                            : sourceId;
        return record;
      }
      hit = flight.hit;
      if (!hit) {
        record.escapedPower += sumComponents(power);
        return record;
      }
      pathLength += flight.distance;
    } else {
      hit = scene.intersect(ray);
      ++record.rays;
      if (!hit) {
        record.escapedPower += sumComponents(power);
        return record;
      }
      pathLength += hit->t * length(ray.direction);
    }
    const SurfacePoint point = scene.surfacePoint(ray, *hit);
    const Material& material = scene.description().materials[point.material];
    const Vec3 n = point.geometricNormal;
    const Vec3 d = normalize(ray.direction);
    if (material.isSpecular()) {
      if (depth >= settings.maxSpecularDepth) {
        record.absorbedPower += sumComponents(power);
        return record;
      }
      // The shared BSDF (mirror, Fresnel-sampled dielectric), in flux mode.
      const Bsdf bsdf(material.kind, scene.baseColor(point), material.ior, point.shadingNormal, n);
      const float uLobe = rng.next1D();
      const std::optional<BsdfSample> sample = bsdf.sample(-d, uLobe, rng.next2D(), TransportMode::Importance);
      if (!sample) {
        record.absorbedPower += sumComponents(power);
        return record;
      }
      const Rgb next = power * sample->weight;
      const Vec3 newDirection = sample->direction;
      record.absorbedPower += sumComponents(power) - sumComponents(next);
      power = next;
      record.flags |= 1;  // kLinkSpecular
      lastSpecularPatch = h.patchOfTriangle(point.triangle);
      const bool refraction = material.kind == MaterialKind::Dielectric && sample->transmitted;
      chain.add(refraction,
                !refraction && lastSpecularPatch != kNoIndex && ctx.planarMirrors &&
                    (*ctx.planarMirrors)[lastSpecularPatch] != 0,
                d, normalize(newDirection));
      if (ctx.media && sample->transmitted) ctx.media->cross(media, point, newDirection);
      ray.origin = offsetRayOrigin(point.position, n, newDirection);
      ray.direction = newDirection;
      ray.tMax = kInfinity;
      if (isBlack(power)) return record;
      continue;
    }

    // Diffuse surface: deposit here.
    record.power = power;
    if (chain.gatherOnly()) record.causticPower = power * source.emittedShare;
    record.patch = h.patchOfTriangle(point.triangle);
    record.uv = h.patchParameters(point.triangle, hit->b1, hit->b2);
    record.backSide = point.frontFace ? 0 : 1;
    const float cosReceiver = std::fabs(dot(d, n));
    const float attenuation = luminance(power) / initialLuminance;
    const float budget = settings.eps * ctx.phiMax;
    const Patch& patch = h.patches()[record.patch];

    // The receiver's chain: clusters (front hits only), then the patch tree, whose depth-k
    // element has a quarter of the area per level (created later, on demand).
    uint32_t clusterPath[64];
    int clusterCount = 0;
    if (!record.backSide && settings.useClusters) {
      uint32_t reversed[64];
      int n = 0;
      for (uint32_t c = h.clusterOfPatch(record.patch); c != kNoIndex && n < 64; c = h.clusters()[c].parent)
        reversed[n++] = c;
      for (int k = 0; k < n; ++k) clusterPath[k] = reversed[n - 1 - k];
      clusterCount = n;
    }
    auto receiverArea = [&](int level) {
      return level < clusterCount ? h.clusters()[clusterPath[level]].area
                                  : patch.area * std::ldexp(1.0f, -2 * (level - clusterCount));
    };
    auto receiverAlbedo = [&](int level) {
      return level < clusterCount ? h.clusters()[clusterPath[level]].albedoLuminance : luminance(patch.albedo);
    };
    // Source chain (surface sources only; lights are points).
    Level chain[128];
    int chainCount = 0;
    if (source.id.kind() == ElementKind::Surface) chainCount = sourceChain(ctx, source.id.index(), chain, 128);

    // Pairwise descent (hierarchical radiosity's oracle): while the pair would transfer
    // more than eps Phi_max, refine the side with the larger area, the receiver towards the
    // hit, the source towards the shooting leaf, down to the minimum area / the leaf.
    int r = 0, sLevel = 0;
    float lastTransfer = 0;
    while (true) {
      // A cluster whose members do not all see each other never receives (its irradiance
      // would reach members on the far side of a wall): go on down its path.
      if (r < clusterCount && ctx.clusterReceivers && !ctx.clusterReceivers->mayReceive(clusterPath[r])) {
        ++r;
        continue;
      }
      const bool rcvIsCluster = r < clusterCount;
      const float aR = receiverArea(r);
      float irradiance;
      if (chainCount > 0) {
        const Level& src = chain[sLevel];
        const bool srcIsCluster = src.id.kind() == ElementKind::Cluster;
        SourceModel pair = model;
        pair.area = src.area;
        pair.radianceScale = src.radiosityLuminance * (srcIsCluster ? 1.0f : sourceCosine);
        irradiance = irradianceEstimate(pair, pathLength, rcvIsCluster ? 1.0f : cosReceiver);
      } else {
        irradiance = irradianceEstimate(model, pathLength, rcvIsCluster ? 1.0f : cosReceiver);
      }
      const float transfer = aR * kPi * receiverAlbedo(r) * irradiance * attenuation;
      lastTransfer = transfer;
      if (!(transfer >= budget)) break;
      const bool canRefineReceiver = rcvIsCluster || aR * 0.25f >= minArea(ctx);
      const bool canRefineSource = sLevel + 1 < chainCount;
      if (canRefineReceiver && (!canRefineSource || aR >= chain[sLevel].area)) ++r;
      else if (canRefineSource) ++sLevel;
      else break;
    }
    // Direct light from an emitter (no mirror or glass on the way) carries the sharp
    // shadows, and clusters are blind to visibility: it lands no higher than the patch, so
    // finely tessellated surfaces keep their shadows (and the penumbra test below runs).
    const bool fromEmitter = source.id.kind() == ElementKind::Light ||
                             (source.id.kind() == ElementKind::Surface &&
                              !isBlack(h.patches()[h.elements()[source.id.index()].patch].frontExitance));
    const bool direct = fromEmitter && !(record.flags & 1);
    // So does light a volume element re-emits: its oracle sees one small source, so the
    // deposit would stop at a top cluster and spread over rooms of patches by area (the
    // Cornell box in fog: its ceiling 40% too bright, bench/MEDIA.md).
    if ((direct || source.id.kind() == ElementKind::Volume) && r < clusterCount) r = clusterCount;
    if (r < clusterCount) {
      record.cluster = clusterPath[r];
    } else {
      int depth = r - clusterCount;
      // Shadow boundaries (penumbrae): the power oracle does not see visibility. Where the
      // receiving element's corners are not all visible from this particle's origin, the
      // element straddles a shadow edge of this source point: descend while that holds, down
      // to the minimum area, so leaves follow the penumbra wherever the direct light is worth
      // an element at all (the oracle put the deposit at this depth).
      if (direct && lastTransfer > 0) {
        const Vec3 origin = ray.origin;
        Vec2 o{0, 0}, e1{1, 0}, e2{0, 1}, st = record.uv;
        for (int k = 0; k < depth; ++k) ElementHierarchy::descendGeometry(patch.isQuad, st, o, e1, e2);
        while (depth < 250) {
          const float childArea = patch.area * std::ldexp(1.0f, -2 * (depth + 1));
          if (childArea < ctx.minArea) break;
          int visible = 0, corners = 0;
          const float shrink = 0.9f;  // just inside the element, off its edges
          const Vec2 centre = o + (e1 + e2) * (patch.isQuad ? 0.5f : 1.0f / 3.0f);
          const Vec2 cornersUv[4] = {o, o + e1, patch.isQuad ? o + e1 + e2 : o + e2, o + e2};
          for (int c = 0; c < (patch.isQuad ? 4 : 3); ++c) {
            const Vec2 q = centre + (cornersUv[c] - centre) * shrink;
            const Vec3 corner = patch.origin + patch.edge1 * q.x + patch.edge2 * q.y;
            const Vec3 toOrigin = origin - corner;
            const Vec3 facing = dot(toOrigin, n) >= 0 ? n : -n;
            Ray shadow{offsetRayOrigin(corner, facing, toOrigin), origin - offsetRayOrigin(corner, facing, toOrigin),
                       0.999f};
            visible += scene.occluded(shadow) ? 0 : 1;
            ++record.rays;
            ++corners;
          }
          if (visible == 0 || visible == corners) break;
          ++depth;
          ElementHierarchy::descendGeometry(patch.isQuad, st, o, e1, e2);
        }
      }
      record.depth = uint8_t(std::min(depth, 255));
    }
    if (chainCount > 0) sourceId = chain[sLevel].id;
    // A link through mirror or glass names the last specular patch (its root element) as
    // its source: pass 2 aims gather rays at what the receiver sees, not at the emitter.
    if ((record.flags & 1) && lastSpecularPatch != kNoIndex) sourceId = ElementId::make(ElementKind::Surface, lastSpecularPatch);
    record.source = sourceId;
    return record;
  }
}

std::vector<ShootingSource> collectShootingSources(const LightSampler& lights, const ElementHierarchy& h,
                                                   const std::vector<uint8_t>& sourceMarks,
                                                   const std::vector<Rgb>& unshot, bool emissionShot,
                                                   double* totalWeight) {
  std::vector<ShootingSource> sources;
  double cumulative = 0;
  if (emissionShot)
    for (uint32_t i = 0; i < lights.lightCount(); ++i) {
      const LightInfo& light = lights.lights()[i];
      if (light.kind == LightKind::Triangle || isBlack(light.power)) continue;  // surfaces shoot as elements
      cumulative += sumComponents(light.power);
      sources.push_back({ElementId::make(ElementKind::Light, i), light.power, Rgb(0.0f), cumulative});
    }
  // In element order; only marked elements can hold unshot radiosity.
  const auto& elements = h.elements();
  forEachMarked(sourceMarks, elements.size(), [&](uint32_t e) {
    if (!elements[e].isLeaf()) return;
    const float weight = elements[e].area * sumComponents(unshot[e]);
    if (!(weight > 0)) return;
    cumulative += weight;
    Rgb emittedShare(0.0f);
    if (emissionShot) {
      const Patch& p = h.patches()[elements[e].patch];
      const Rgb emission = elements[e].backSide ? p.backExitance : p.frontExitance;
      for (int c = 0; c < 3; ++c)
        emittedShare[c] = unshot[e][c] > 0 ? std::clamp(emission[c] / unshot[e][c], 0.0f, 1.0f) : 0.0f;
    }
    sources.push_back({ElementId::make(ElementKind::Surface, e), unshot[e], emittedShare, cumulative});
  });
  *totalWeight = cumulative;
  return sources;
}

}  // namespace twopass
