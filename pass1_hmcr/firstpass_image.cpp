#include "pass1_hmcr/firstpass_image.h"

#include <tbb/parallel_for.h>

#include <cmath>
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
  Rgb albedo{0.0f};   // black when no diffuse surface is reached
  Vec3 normal{0.0f};  // first hit
  float depth = 0;    // first hit distance
  bool hitSomething = false;
};

FirstPassSample traceCameraPath(const RenderScene& scene, const Pass1Solution& solution, const CornerValues* corners,
                                Ray ray, const FirstPassImageSettings& settings, RandomStream& rng) {
  FirstPassSample sample;
  Rgb throughput{1.0f};
  Rgb albedoTint{1.0f};  // throughput without the eta^2 radiance compression, as the path tracer's
  for (int depth = 0;; ++depth) {
    const std::optional<Hit> hit = scene.intersect(ray);
    if (!hit) return sample;
    const SurfacePoint point = scene.surfacePoint(ray, *hit);
    if (depth == 0) {
      sample.hitSomething = true;
      sample.normal = point.frontFace ? point.shadingNormal : -point.shadingNormal;
      sample.depth = hit->t * length(ray.direction);
    }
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
      albedoTint *= s->weight / s->radianceScale;
      ray = Ray{offsetRayOrigin(point.position, point.geometricNormal, s->direction), s->direction};
      continue;
    }
    // Diffuse: the stored solution, reflected part re-modulated by the local albedo.
    const Rgb baseColor = scene.baseColor(point);
    sample.albedo = albedoTint * baseColor;
    const ElementId leaf = solution.leafAt(hit->triangle, hit->b1, hit->b2, point.frontFace);
    if (!leaf.valid()) return sample;
    const Rgb irradiance = corners ? solution.smoothIrradiance(*corners, hit->triangle, hit->b1, hit->b2, point.frontFace)
                                   : solution.irradianceOf(leaf);
    sample.radiance += throughput * baseColor * irradiance * kInvPi;
    sample.elementColour = falseColour(leaf);
    return sample;
  }
}

}  // namespace

RenderedImage renderFirstPassImage(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                   const FirstPassImageSettings& settings) {
  if (settings.samplesPerPixel < 1) throw InputError("first-pass image: samples per pixel must be >= 1");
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
  const int width = settings.width, height = settings.height;
  const size_t pixels = size_t(width) * size_t(height);
  RenderedImage image;
  image.width = width;
  image.height = height;
  ImageLayer beauty{"", {"R", "G", "B", "A"}, std::vector<float>(pixels * 4, 0.0f)};
  ImageLayer albedo{"albedo", {"R", "G", "B"}, std::vector<float>(pixels * 3, 0.0f)};
  ImageLayer normal{"N", {"X", "Y", "Z"}, std::vector<float>(pixels * 3, 0.0f)};
  ImageLayer distance{"Z", {"Z"}, std::vector<float>(pixels, kInfinity)};
  ImageLayer elements{"elements", {"R", "G", "B"}, std::vector<float>(pixels * 3, 0.0f)};
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const uint64_t pixel = uint64_t(y) * uint64_t(width) + uint64_t(x);
        // Sums in double, divided in double, as every other method's film
        // (image/sample_accumulator.h).
        double sum[3] = {0, 0, 0}, albedoSum[3] = {0, 0, 0}, normalSum[3] = {0, 0, 0};
        double depthSum = 0;
        int depthSamples = 0;
        for (int s = 0; s < settings.samplesPerPixel; ++s) {
          RandomStream rng(settings.seed, pixel, uint64_t(s));
          const Vec2 jitter = settings.samplesPerPixel == 1 ? Vec2{0.5f, 0.5f} : rng.next2D();
          const FirstPassSample sample = traceCameraPath(
              scene, solution, corners, pinhole.generateRay(float(x) + jitter.x, float(y) + jitter.y), settings, rng);
          for (int c = 0; c < 3; ++c) {
            sum[c] += sample.radiance[c];
            albedoSum[c] += sample.albedo[c];
            normalSum[c] += sample.normal[c];
          }
          if (sample.hitSomething) {
            depthSum += sample.depth;
            ++depthSamples;
          }
          if (s == 0) {
            float* e = &elements.pixels[pixel * 3];
            e[0] = sample.elementColour.x, e[1] = sample.elementColour.y, e[2] = sample.elementColour.z;
          }
        }
        const double inv = 1.0 / double(settings.samplesPerPixel);
        float* p = &beauty.pixels[pixel * 4];
        float* a = &albedo.pixels[pixel * 3];
        for (int c = 0; c < 3; ++c) {
          p[c] = float(sum[c] * inv);
          a[c] = float(albedoSum[c] * inv);
        }
        p[3] = 1.0f;
        const double normalLength =
            std::sqrt(normalSum[0] * normalSum[0] + normalSum[1] * normalSum[1] + normalSum[2] * normalSum[2]);
        if (normalLength > 0)
          for (int c = 0; c < 3; ++c) normal.pixels[pixel * 3 + size_t(c)] = float(normalSum[c] / normalLength);
        if (depthSamples > 0) distance.pixels[pixel] = float(depthSum / depthSamples);
      }
  });
  image.layers.push_back(std::move(beauty));
  image.layers.push_back(std::move(albedo));
  image.layers.push_back(std::move(normal));
  image.layers.push_back(std::move(distance));
  image.layers.push_back(std::move(elements));
  image.metadata = {{"method", "firstpass"},
                    {"shading", settings.smooth ? "smooth" : "flat"},
                    {"spp", std::to_string(settings.samplesPerPixel)},
                    {"seed", std::to_string(settings.seed)},
                    {"pass1Particles", std::to_string(solution.statistics.particles)},
                    {"pass1Iterations", std::to_string(solution.statistics.iterations)},
                    {"pass1Elements", std::to_string(solution.hierarchy.elements().size())},
                    {"pass1Leaves", std::to_string(solution.leafCount())},
                    {"pass1Links", std::to_string(solution.links.size())}};
  return image;
}

}  // namespace twopass
