#include "radiosity/radiosity_image.h"

#include <string>

#include "core/rng.h"
#include "scene/camera_rays.h"

namespace twopass {
namespace {

constexpr int kMaxBoundaryCrossings = 16;

Rgb falseColour(uint32_t element) {
  const uint64_t h = mix64(uint64_t(element) + 1);
  return {float((h >> 8) & 255) / 255.0f, float((h >> 24) & 255) / 255.0f, float((h >> 40) & 255) / 255.0f};
}

class RadiosityWorker final : public PixelWorker {
 public:
  RadiosityWorker(const RenderScene& scene, const RadiositySolution& solution, const PinholeCamera& camera,
                  const RadiosityImageSettings& settings)
      : scene_(scene), solution_(solution), camera_(camera), settings_(settings),
        ambient_(settings.ambient ? solution.ambientIrradiance() : Rgb(0.0f)) {}

  FilmSample trace(int x, int y, uint32_t sampleIndex) const override {
    const uint64_t pixel = uint64_t(y) * uint64_t(settings_.width) + uint64_t(x);
    RandomStream rng(settings_.seed, pixel, uint64_t(sampleIndex));
    const Vec2 jitter = settings_.samplesPerPixel == 1 ? Vec2{0.5f, 0.5f} : rng.next2D();
    Ray ray = camera_.generateRay(float(x) + jitter.x, float(y) + jitter.y);
    FilmSample sample;
    float travelled = 0;
    for (int crossing = 0; crossing <= kMaxBoundaryCrossings; ++crossing) {
      ++sample.rays;
      const std::optional<Hit> hit = scene_.intersect(ray);
      if (!hit) return sample;
      const SurfacePoint point = scene_.surfacePoint(ray, *hit);
      if (!solution_.mesh.meshed(hit->triangle)) {  // an index-matched boundary: as if absent
        travelled += hit->t * length(ray.direction);
        ray = Ray{scene_.spawnRayOrigin(point, ray.direction), ray.direction};
        continue;
      }
      sample.hitSomething = true;
      sample.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
      sample.depth = travelled + hit->t * length(ray.direction);
      const Material& material = scene_.description().materials[point.material];
      if (material.isEmissive() && (point.frontFace || material.doubleSided)) sample.radiance += material.emission;
      const MeshLocation at = solution_.mesh.locate(hit->triangle, hit->b1, hit->b2);
      const RadiosityElement& element = solution_.mesh.elements()[at.element];
      const size_t side = point.frontFace ? 0 : 1;
      Rgb irradiance{0.0f};
      for (int k = 0; k < 3; ++k) {
        const float weight = settings_.smooth ? at.weights[k] : 1.0f / 3.0f;
        irradiance += solution_.irradiance[2 * size_t(element.vertices[k]) + side] * weight;
      }
      // Textured surfaces: the local colour (the solve used the element's mean).
      const Rgb albedo = material.baseColorTexture >= 0 ? scene_.baseColor(point) : element.albedo;
      sample.layers[0] = albedo;
      sample.radiance += albedo * (irradiance + ambient_) * kInvPi;
      sample.firstSampleLayer = falseColour(at.element);
      return sample;
    }
    return sample;
  }

 private:
  const RenderScene& scene_;
  const RadiositySolution& solution_;
  const PinholeCamera& camera_;
  const RadiosityImageSettings& settings_;
  Rgb ambient_;
};

}  // namespace

CameraRenderResult renderRadiosity(const RenderScene& scene, const RadiositySolution& solution, const Camera& camera,
                                   const RadiosityImageSettings& settings, const CancelToken& cancel,
                                   const ProgressCallback& progress, std::chrono::steady_clock::time_point start) {
  validateCameraRenderSettings(settings, "radiosity image");
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const RadiosityWorker worker(scene, solution, pinhole, settings);
  const RadiosityStatistics& s = solution.statistics;
  const CameraRenderJob job{"radiosity",
                            "radiosity image",
                            start,
                            {{"shading", settings.smooth ? "smooth" : "flat"},
                             {"ambient", settings.ambient ? "on" : "off"},
                             {"radiosityElements", std::to_string(solution.mesh.elements().size())},
                             {"radiosityVertices", std::to_string(solution.mesh.vertexCount())},
                             {"radiosityShots", std::to_string(s.shots)},
                             {"radiosityUnshot", std::to_string(s.unshotFraction())},
                             {"radiositySeconds", std::to_string(s.seconds)},
                             {"radiositySecondsToUnshot1", std::to_string(s.secondsToUnshot1)},
                             {"radiositySecondsToUnshot01", std::to_string(s.secondsToUnshot01)},
                             {"radiosityRays", std::to_string(s.rays)},
                             {"radiosityBytes", std::to_string(s.bytes)}}};
  return renderCameraImage(settings, FilmLayout{{"albedo"}, 0, "elements"}, worker, job, cancel, progress);
}

}  // namespace twopass
