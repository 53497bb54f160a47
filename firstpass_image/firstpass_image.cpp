#include "firstpass_image/firstpass_image.h"

#include <string>

#include "core/rng.h"
#include "pass1_solution/volume_march.h"
#include "materials/bsdf.h"
#include "scene/camera_rays.h"

namespace twopass {
namespace {

Rgb falseColour(ElementId id) {
  const uint64_t h = mix64(id.bits);
  return {float((h >> 8) & 255) / 255.0f, float((h >> 24) & 255) / 255.0f, float((h >> 40) & 255) / 255.0f};
}

// One camera path to its first diffuse hit, read from the solution. Layers: albedo; the
// first-sample layer is the leaf's false colour.
class FirstPassWorker final : public PixelWorker {
 public:
  FirstPassWorker(const RenderScene& scene, const Pass1Solution& solution, const CornerValues* corners,
                  const PinholeCamera& camera, const FirstPassImageSettings& settings)
      : scene_(scene), solution_(solution), corners_(corners), camera_(camera), settings_(settings), media_(scene),
        cameraMedia_(media_.stackAt(camera.position())) {}

  FilmSample trace(int x, int y, uint32_t sampleIndex) const override {
    const uint64_t pixel = uint64_t(y) * uint64_t(settings_.width) + uint64_t(x);
    RandomStream rng(settings_.seed, pixel, uint64_t(sampleIndex));
    const Vec2 jitter = settings_.samplesPerPixel == 1 ? Vec2{0.5f, 0.5f} : rng.next2D();
    return tracePath(camera_.generateRay(float(x) + jitter.x, float(y) + jitter.y), rng);
  }

 private:
  FilmSample tracePath(Ray ray, RandomStream& rng) const {
    FilmSample sample;
    Rgb throughput{1.0f};
    Rgb albedoTint{1.0f};  // throughput without the eta^2 radiance compression, as the path tracer's
    MediumStack media = cameraMedia_;
    float travelled = 0;  // before `ray` began (index-matched boundaries crossed)
    for (int depth = 0;; ++depth) {
      ++sample.rays;
      std::optional<Hit> hit = scene_.intersect(ray);
      // Through the media to the next visible surface: the volume elements' light in front of
      // it, its own seen attenuated; index-matched boundaries crossed as if absent.
      for (int crossing = 0; media_.any(); ++crossing) {
        const MediumIndex medium = media.current();
        const MediumSegment inside = media_.segment(medium, ray, hit ? hit->t : kInfinity);
        if (!inside.empty()) {
          const MediumMarch march = marchThroughVolumeElements(solution_, media_, medium, ray, inside);
          sample.radiance += throughput * march.inScattered;
          throughput *= march.transmittance;
        }
        if (!hit || crossing == SceneMedia::kMaxCrossings) break;
        if (!scene_.material(hit->triangle).isIndexMatchedBoundary()) break;
        const SurfacePoint boundary = scene_.surfacePoint(ray, *hit);
        throughput *= scene_.baseColor(boundary);
        albedoTint *= scene_.baseColor(boundary);
        media_.cross(media, boundary, ray.direction);
        if (depth == 0) travelled += hit->t;
        ray = Ray{scene_.spawnRayOrigin(boundary, ray.direction), ray.direction};
        ++sample.rays;
        hit = scene_.intersect(ray);
      }
      if (!hit) return sample;
      const SurfacePoint point = scene_.surfacePoint(ray, *hit);
      if (depth == 0) {
        sample.hitSomething = true;
        sample.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
        sample.depth = travelled + hit->t * length(ray.direction);
      }
      const Material& material = scene_.description().materials[point.material];
      const bool emitting = material.isEmissive() && (point.frontFace || material.doubleSided);
      if (emitting) sample.radiance += throughput * material.emission;
      if (material.isSpecular()) {
        if (depth >= settings_.maxDepth) return sample;
        const Bsdf bsdf(material.kind, scene_.baseColor(point), material.ior, point.shadingNormal,
                        point.geometricNormal);
        const float uLobe = rng.next1D();
        const std::optional<BsdfSample> s =
            bsdf.sample(-normalize(ray.direction), uLobe, rng.next2D(), TransportMode::Radiance);
        if (!s) return sample;
        throughput *= s->weight;
        albedoTint *= s->weight / s->radianceScale;
        if (s->transmitted) media_.cross(media, point, s->direction);
        ray = Ray{offsetRayOrigin(point.position, point.geometricNormal, s->direction), s->direction};
        continue;
      }
      // Diffuse: the stored solution, reflected part re-modulated by the local albedo.
      const Rgb baseColor = scene_.baseColor(point);
      sample.layers[0] = albedoTint * baseColor;
      const ElementId leaf = solution_.leafAt(hit->triangle, hit->b1, hit->b2, point.frontFace);
      if (!leaf.valid()) return sample;
      const Rgb irradiance = corners_ ? solution_.smoothIrradiance(*corners_, hit->triangle, hit->b1, hit->b2,
                                                                   point.frontFace)
                                      : solution_.irradianceOf(leaf);
      sample.radiance += throughput * baseColor * irradiance * kInvPi;
      sample.firstSampleLayer = falseColour(leaf);
      return sample;
    }
  }

  const RenderScene& scene_;
  const Pass1Solution& solution_;
  const CornerValues* corners_;
  const PinholeCamera& camera_;
  const FirstPassImageSettings& settings_;
  SceneMedia media_;
  MediumStack cameraMedia_;
};

}  // namespace

CameraRenderResult renderFirstPass(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings, const CancelToken& cancel,
                                   const ProgressCallback& progress, std::chrono::steady_clock::time_point start) {
  validateCameraRenderSettings(settings, "first-pass image");
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  // A solution seen mid-solve (or never prepared) has no corner table: build a local one.
  CornerValues localCorners;
  const CornerValues* corners = nullptr;
  if (settings.smooth) {
    if (solution.hasCornerValues()) {
      corners = &solution.cornerValues();
    } else {
      localCorners = solution.computeCornerValues();
      corners = &localCorners;
    }
  }
  const FirstPassWorker worker(scene, solution, corners, pinhole, settings);
  const CameraRenderJob job{"firstpass",
                            "firstpass",
                            start,
                            {{"shading", settings.smooth ? "smooth" : "flat"},
                             {"pass1Particles", std::to_string(solution.statistics.particles)},
                             {"pass1Iterations", std::to_string(solution.statistics.iterations)},
                             {"pass1Elements", std::to_string(solution.hierarchy.elements().size())},
                             {"pass1Leaves", std::to_string(solution.leafCount())},
                             {"pass1Links", std::to_string(solution.links.size())}}};
  return renderCameraImage(settings, FilmLayout{{"albedo"}, 0, "elements"}, worker, job, cancel, progress);
}

RenderedImage renderFirstPassImage(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings) {
  return renderFirstPass(scene, solution, camera, settings, CancelToken{}, {}).image;
}

}  // namespace twopass
