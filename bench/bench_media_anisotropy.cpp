// What isotropic re-emission costs pass 1 in an anisotropic medium (issue 24, bench/MEDIA.md):
// the Cornell box filled with fog of g = 0 and g = 0.6 (the same coefficients), the radiance
// B / pi pass 1 holds at a few wall points against the reference path tracer looking at the
// same points from 2 mm (the fog in between is negligible). A volume element keeps no
// incoming direction, so it re-emits isotropically: exact for g = 0, biased otherwise.
//
//     build/bench_media_anisotropy [--particles N] [--spp S] [--eps E] [--sigma-a A] [--sigma-s S]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "pass1_hmcr/pass1_solver.h"
#include "path_tracer/path_tracer.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

struct Probe {
  const char* name;
  Vec3 point;   // on the wall
  Vec3 normal;  // into the room
};

const Probe kProbes[] = {{"floor, front left", {0.1f, 0.0f, 0.45f}, {0, 1, 0}},
                         {"back wall centre", {0.278f, 0.274f, 0.5592f}, {0, 0, -1}},
                         {"ceiling corner", {0.08f, 0.5488f, 0.08f}, {0, -1, 0}},
                         {"green wall centre", {0.0f, 0.274f, 0.28f}, {1, 0, 0}}};

// Pass 1's B / pi around the probe: leaves hit by 64 rays on a 2 cm disc, averaged.
Rgb pass1Radiance(const RenderScene& scene, const Pass1Solution& s, const Probe& probe) {
  const Frame frame(probe.normal);
  Rgb sum(0.0f);
  int n = 0;
  for (int i = 0; i < 64; ++i) {
    const float r = 0.02f * std::sqrt((i + 0.5f) / 64.0f), phi = 2.39996f * float(i);
    const Vec3 at = probe.point + frame.s * (r * std::cos(phi)) + frame.t * (r * std::sin(phi));
    const std::optional<Hit> hit = scene.intersect(Ray{at + probe.normal * 0.01f, -probe.normal});
    if (!hit) continue;
    sum += s.radiosityOf(s.leafAt(hit->triangle, hit->b1, hit->b2, true));
    ++n;
  }
  return n ? sum / (float(n) * kPi) : Rgb(0.0f);
}

Rgb pathRadiance(const RenderScene& scene, const LightSampler& lights, const Probe& probe, uint32_t spp) {
  Camera c;
  c.position = probe.point + probe.normal * 0.002f;
  c.forward = -probe.normal;
  c.up = std::fabs(probe.normal.y) > 0.5f ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
  c.yfov = 0.5f;
  const int size = 8;
  const PinholeCamera camera(c, size, size);
  PathTracerSettings settings;
  settings.width = size;
  settings.height = size;
  const PathTracer tracer(scene, lights, camera, settings);
  Rgb sum(0.0f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      for (uint32_t k = 0; k < spp; ++k) sum += tracer.trace(x, y, k).radiance;
  return sum / float(size * size * spp);
}

}  // namespace
}  // namespace twopass

int main(int argc, char** argv) {
  using namespace twopass;
  uint64_t particles = 2'000'000;
  uint32_t spp = 4096;
  float eps = Pass1Settings().eps, fogA = 0.2f, fogS = 2.0f;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--particles")) particles = std::strtoull(argv[i + 1], nullptr, 10);
    if (!std::strcmp(argv[i], "--spp")) spp = uint32_t(std::strtoul(argv[i + 1], nullptr, 10));
    if (!std::strcmp(argv[i], "--eps")) eps = std::strtof(argv[i + 1], nullptr);
    if (!std::strcmp(argv[i], "--sigma-a")) fogA = std::strtof(argv[i + 1], nullptr);
    if (!std::strcmp(argv[i], "--sigma-s")) fogS = std::strtof(argv[i + 1], nullptr);
  }
  std::printf("Cornell box in fog sigma_a %g, sigma_s %g 1/m; pass 1 %llu particles (eps %g), path tracer %u spp x 64 px\n\n",
              double(fogA), double(fogS), static_cast<unsigned long long>(particles), double(eps), spp);
  std::printf("| g | probe | pass 1 B/pi (R, G, B) | path (R, G, B) | pass 1 / path - 1 (mean of RGB) |\n");
  std::printf("| ---: | --- | --- | --- | ---: |\n");
  // g "none": the box without fog, where pass 1 and the path tracer must agree already.
  for (float g : {-2.0f, 0.0f, 0.6f}) {
    SceneDescription d = loadGltfScene(TWOPASS_SOURCE_DIR "/scenes/cornell-box/cornell-box.gltf");
    if (g > -1.0f) {
      d.media.push_back(HomogeneousMedium{"fog", Rgb(fogA), Rgb(fogS), g});
      d.sceneMedium = MediumIndex(d.media.size() - 1);
    }
    const RenderScene scene(std::move(d));
    Pass1Settings settings;
    settings.particles = particles;
    settings.eps = eps;
    const Pass1Solution s = solvePass1(scene, settings);
    const LightSampler lights(scene);
    std::printf("| | (%zu volume elements, %zu surface elements) | | | |\n", s.volumes.size(), s.hierarchy.elements().size());
    const std::string gText = g > -1.0f ? std::to_string(g).substr(0, 3) : "no fog";
    for (const Probe& probe : kProbes) {
      const Rgb a = pass1Radiance(scene, s, probe), b = pathRadiance(scene, lights, probe, spp);
      std::printf("| %s | %s | %.4f, %.4f, %.4f | %.4f, %.4f, %.4f | %+.1f%% |\n", gText.c_str(), probe.name, a.x, a.y, a.z, b.x, b.y,
                  b.z, 100.0 * (sumComponents(a) / sumComponents(b) - 1.0));
      std::fflush(stdout);
    }
  }
  return 0;
}
