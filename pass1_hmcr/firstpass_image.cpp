#include "pass1_hmcr/firstpass_image.h"

#include <tbb/parallel_for.h>

#include <string>

#include "core/error.h"
#include "core/rng.h"
#include "materials/bsdf.h"
#include "scene/camera_rays.h"

namespace twopass {
namespace {

Rgb falseColour(ElementId id) {
  const uint64_t h = mix64(id.bits);
  return {float((h >> 8) & 255) / 255.0f, float((h >> 24) & 255) / 255.0f, float((h >> 40) & 255) / 255.0f};
}

struct FirstPassSample {
  Rgb radiance{0.0f};
  Rgb elementColour{0.0f};
};

FirstPassSample traceCameraPath(const RenderScene& scene, const Pass1Solution& solution, bool smooth, Ray ray,
                                const FirstPassImageSettings& settings, RandomStream& rng) {
  FirstPassSample sample;
  Rgb throughput{1.0f};
  for (int depth = 0;; ++depth) {
    const std::optional<Hit> hit = scene.intersect(ray);
    if (!hit) return sample;
    const SurfacePoint point = scene.surfacePoint(ray, *hit);
    const Material& material = scene.description().materials[point.material];
    const bool emitting = material.isEmissive() && (point.frontFace || material.doubleSided);
    if (emitting) sample.radiance += throughput * material.emission;
    if (material.isSpecular()) {
      if (depth >= settings.maxSpecularDepth) return sample;
      const Bsdf bsdf(material.kind, scene.baseColor(point), material.ior, point.shadingNormal,
                      point.geometricNormal);
      const float uLobe = rng.next1D();
      const std::optional<BsdfSample> s =
          bsdf.sample(-normalize(ray.direction), uLobe, rng.next2D(), TransportMode::Radiance);
      if (!s) return sample;
      throughput *= s->weight;
      ray = Ray{offsetRayOrigin(point.position, point.geometricNormal, s->direction), s->direction};
      continue;
    }
    // Diffuse: the stored solution, reflected part re-modulated by the local albedo.
    const ElementId leaf = solution.leafAt(hit->triangle, hit->b1, hit->b2, point.frontFace);
    if (!leaf.valid()) return sample;
    const Rgb irradiance = smooth ? solution.smoothIrradiance(hit->triangle, hit->b1, hit->b2, point.frontFace)
                               : solution.irradianceOf(leaf);
    sample.radiance += throughput * scene.baseColor(point) * irradiance * kInvPi;
    if (depth == 0 || isBlack(sample.elementColour)) sample.elementColour = falseColour(leaf);
    return sample;
  }
}

}  // namespace

RenderedImage renderFirstPassImage(const RenderScene& scene, Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings) {
  if (settings.samplesPerPixel < 1) throw InputError("first-pass image: samples per pixel must be >= 1");
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  if (settings.smooth && !solution.hasCornerValues()) solution.buildCornerValues();
  const bool smooth = settings.smooth;
  const int width = settings.width, height = settings.height;
  RenderedImage image;
  image.width = width;
  image.height = height;
  ImageLayer beauty{"", {"R", "G", "B", "A"}, std::vector<float>(size_t(width) * height * 4, 0.0f)};
  ImageLayer elements{"elements", {"R", "G", "B"}, std::vector<float>(size_t(width) * height * 3, 0.0f)};
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const uint64_t pixel = uint64_t(y) * uint64_t(width) + uint64_t(x);
        Rgb sum{0.0f};
        for (int s = 0; s < settings.samplesPerPixel; ++s) {
          RandomStream rng(settings.seed, pixel, uint64_t(s));
          const Vec2 jitter = settings.samplesPerPixel == 1 ? Vec2{0.5f, 0.5f} : rng.next2D();
          const FirstPassSample sample =
              traceCameraPath(scene, solution, smooth, pinhole.generateRay(float(x) + jitter.x, float(y) + jitter.y), settings, rng);
          sum += sample.radiance;
          if (s == 0) {
            float* e = &elements.pixels[pixel * 3];
            e[0] = sample.elementColour.x, e[1] = sample.elementColour.y, e[2] = sample.elementColour.z;
          }
        }
        sum /= float(settings.samplesPerPixel);
        float* p = &beauty.pixels[pixel * 4];
        p[0] = sum.x, p[1] = sum.y, p[2] = sum.z, p[3] = 1.0f;
      }
  });
  image.layers.push_back(std::move(beauty));
  image.layers.push_back(std::move(elements));
  image.metadata = {{"method", "firstpass"},
                    {"shading", smooth ? "smooth" : "flat"},
                    {"spp", std::to_string(settings.samplesPerPixel)},
                    {"pass1Particles", std::to_string(solution.statistics.particles)},
                    {"pass1Elements", std::to_string(solution.hierarchy.elements().size())}};
  return image;
}

}  // namespace twopass
