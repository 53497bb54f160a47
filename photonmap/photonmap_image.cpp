#include "photonmap/photonmap_image.h"

#include <string>

#include "core/error.h"
#include "core/pixel_sampler.h"
#include "materials/bsdf.h"
#include "scene/camera_rays.h"

namespace twopass {
namespace {

// Mirror and glass bounces a gather ray follows to a diffuse surface; index-matched
// boundaries crossed by any ray.
constexpr int kMaxGatherSpecular = 16;
constexpr int kMaxBoundaryCrossings = 16;

struct LightParts {
  Rgb direct{0.0f}, caustic{0.0f}, indirect{0.0f};
};

class PhotonMapWorker final : public PixelWorker {
 public:
  PhotonMapWorker(const RenderScene& scene, const LightSampler& lights, const PhotonMaps& maps,
                  const PinholeCamera& camera, const PhotonMapImageSettings& settings)
      : scene_(scene), lights_(lights), maps_(maps), camera_(camera), settings_(settings) {}

  FilmSample trace(int x, int y, uint32_t sampleIndex) const override {
    const uint64_t pixel = uint64_t(y) * uint64_t(settings_.width) + uint64_t(x);
    // Stratified over the pixel's samples (Sobol sets): film, light and gather directions.
    PixelSampler sampler(settings_.seed, pixel, sampleIndex);
    const Vec2 jitter = sampler.next2D();
    Ray ray = camera_.generateRay(float(x) + jitter.x, float(y) + jitter.y);
    FilmSample sample;
    LightParts parts;
    Rgb throughput(1.0f);
    Rgb albedo(0.0f);
    for (int depth = 0;; ++depth) {
      float travelled = 0;
      std::optional<Hit> hit = nextSurface(ray, throughput, sample.rays, travelled);
      if (!hit) break;
      const SurfacePoint point = scene_.surfacePoint(ray, *hit);
      const Material& material = scene_.description().materials[point.material];
      const Vec3 wo = -normalize(ray.direction);
      if (depth == 0) {
        sample.hitSomething = true;
        sample.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
        sample.depth = travelled + hit->t * length(ray.direction);
      }
      if (material.isEmissive()) sample.radiance += throughput * lights_.emittedRadiance(point.triangle, wo);
      if (depth >= settings_.maxDepth) break;
      const Rgb baseColor = scene_.baseColor(point);
      const Bsdf bsdf(material.kind, baseColor, material.ior, point.shadingNormal, point.geometricNormal);
      if (bsdf.isSpecular()) {
        const float uLobe = sampler.next2D().x;
        const Vec2 uDirection = sampler.next2D();
        const std::optional<BsdfSample> s = bsdf.sample(wo, uLobe, uDirection, TransportMode::Radiance);
        if (!s) break;
        throughput *= s->weight;
        if (isBlack(throughput)) break;
        ray = Ray{scene_.spawnRayOrigin(point, s->direction), s->direction};
        continue;
      }
      albedo = baseColor;
      shadeDiffuse(point, bsdf, baseColor, wo, throughput, sampler, parts, sample.rays);
      break;
    }
    sample.radiance += parts.direct + parts.caustic + parts.indirect;
    sample.layers = {parts.direct, parts.caustic, parts.indirect, albedo};
    return sample;
  }

 private:
  // The next hit that is not an index-matched boundary (those are crossed, tinting `tint`).
  std::optional<Hit> nextSurface(Ray& ray, Rgb& tint, uint32_t& rays, float& travelled) const {
    for (int crossing = 0;; ++crossing) {
      ++rays;
      const std::optional<Hit> hit = scene_.intersect(ray);
      if (!hit || crossing == kMaxBoundaryCrossings || !scene_.material(hit->triangle).isIndexMatchedBoundary())
        return hit;
      const SurfacePoint boundary = scene_.surfacePoint(ray, *hit);
      tint *= scene_.baseColor(boundary);
      travelled += hit->t * length(ray.direction);
      ray = Ray{scene_.spawnRayOrigin(boundary, ray.direction), ray.direction};
    }
  }

  Rgb globalRadiance(const SurfacePoint& point, Vec3 wo, Rgb baseColor) const {
    const Vec3 facing = dot(point.shadingNormal, wo) >= 0.0f ? point.shadingNormal : -point.shadingNormal;
    const PhotonMapSettings& s = maps_.settings;
    return baseColor * kInvPi * maps_.global.irradiance(point.position, facing, s.neighbours, s.maxRadius, s.filter).irradiance;
  }

  void shadeDiffuse(const SurfacePoint& point, const Bsdf& bsdf, Rgb baseColor, Vec3 wo, Rgb throughput,
                    PixelSampler& sampler, LightParts& parts, uint32_t& rays) const {
    const PhotonMapSettings& s = maps_.settings;
    const Vec3 facing = dot(point.shadingNormal, wo) >= 0.0f ? point.shadingNormal : -point.shadingNormal;
    const Vec3 origin = scene_.spawnRayOrigin(point, wo);
    // Direct light: one light sample (emission reached by gather rays is not counted).
    const float uLight = sampler.next2D().x;
    const Vec2 uLightPoint = sampler.next2D();
    if (lights_.lightCount() > 0) {
      const DirectLightSample light = lights_.sampleDirect(origin, uLight, uLightPoint);
      if (light.pdf > 0.0f && !isBlack(light.radiance)) {
        const Rgb f = bsdf.evaluate(wo, light.direction);
        if (!isBlack(f)) {
          ++rays;
          if (!scene_.occluded(shadowRayTowards(scene_, lights_, origin, light)))
            parts.direct += throughput * f * light.radiance / light.pdf;
        }
      }
    }
    // Caustics: the caustic map's estimate times the diffuse BSDF.
    if (maps_.caustic.size() > 0)
      parts.caustic += throughput * baseColor * kInvPi *
                       maps_.caustic.irradiance(point.position, facing, s.neighbours, s.maxRadius, s.filter).irradiance;
    // Indirect light: the final gather.
    const float share = 1.0f / float(settings_.gatherRays);
    for (int g = 0; g < settings_.gatherRays; ++g) {
      const std::optional<BsdfSample> first = bsdf.sample(wo, 0.5f, sampler.next2D(), TransportMode::Radiance);
      if (!first) continue;
      Rgb weight = throughput * first->weight * share;
      Ray ray{scene_.spawnRayOrigin(point, first->direction), first->direction};
      for (int bounce = 0; bounce <= kMaxGatherSpecular; ++bounce) {
        float travelled = 0;
        const std::optional<Hit> hit = nextSurface(ray, weight, rays, travelled);
        if (!hit) break;
        const SurfacePoint at = scene_.surfacePoint(ray, *hit);
        const Material& material = scene_.description().materials[at.material];
        const Vec3 back = -normalize(ray.direction);
        const Rgb color = scene_.baseColor(at);
        const Bsdf atBsdf(material.kind, color, material.ior, at.shadingNormal, at.geometricNormal);
        const float uAtLobe = sampler.next2D().x;
        const Vec2 uAt = sampler.next2D();
        if (!atBsdf.isSpecular()) {
          parts.indirect += weight * globalRadiance(at, back, color);
          break;
        }
        const std::optional<BsdfSample> s2 = atBsdf.sample(back, uAtLobe, uAt, TransportMode::Radiance);
        if (!s2) break;
        weight *= s2->weight;
        if (isBlack(weight)) break;
        ray = Ray{scene_.spawnRayOrigin(at, s2->direction), s2->direction};
      }
    }
  }

  const RenderScene& scene_;
  const LightSampler& lights_;
  const PhotonMaps& maps_;
  const PinholeCamera& camera_;
  const PhotonMapImageSettings& settings_;
};

const char* filterName(PhotonFilter filter) { return filter == PhotonFilter::Cone ? "cone" : "epanechnikov"; }

}  // namespace

void validatePhotonMapImageSettings(const PhotonMapImageSettings& settings) {
  validateCameraRenderSettings(settings, "photon map image");
  if (settings.gatherRays < 1 || settings.gatherRays > 4096)
    throw InputError("photon map image: the gather rays must be 1 to 4096, not " + std::to_string(settings.gatherRays));
}

CameraRenderResult renderPhotonMap(const RenderScene& scene, const LightSampler& lights, const PhotonMaps& maps,
                                   const Camera& camera, const PhotonMapImageSettings& settings,
                                   const CancelToken& cancel, const ProgressCallback& progress,
                                   std::chrono::steady_clock::time_point start) {
  validatePhotonMapImageSettings(settings);
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const PhotonMapWorker worker(scene, lights, maps, pinhole, settings);
  const PhotonStatistics& s = maps.statistics;
  const CameraRenderJob job{"photonmap",
                            "photonmap image",
                            start,
                            {{"photonGlobalStored", std::to_string(maps.global.size())},
                             {"photonGlobalEmitted", std::to_string(s.globalEmitted)},
                             {"photonCausticStored", std::to_string(maps.caustic.size())},
                             {"photonCausticEmitted", std::to_string(s.causticEmitted)},
                             {"photonBytes", std::to_string(maps.bytes())},
                             {"photonTraceSeconds", std::to_string(s.tracingSeconds)},
                             {"photonBuildSeconds", std::to_string(s.buildSeconds)},
                             {"photonNeighbours", std::to_string(maps.settings.neighbours)},
                             {"photonMaxRadius", std::to_string(maps.settings.maxRadius)},
                             {"photonFilter", filterName(maps.settings.filter)},
                             {"gatherRays", std::to_string(settings.gatherRays)}}};
  return renderCameraImage(settings, FilmLayout{{"direct", "caustic", "indirect", "albedo"}, 3, {}}, worker, job,
                           cancel, progress);
}

}  // namespace twopass
