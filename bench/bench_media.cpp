// Pass 1 through participating media (issue 24; results in bench/MEDIA.md): on every scene of
// scenes/media/ and the media stress scenes, the elements, links, bytes, time and energy of a
// pass 1 of a fixed particle count, with a check that nothing is NaN; and each scene again
// with its media removed, for the cost of media at equal particles.
//
//     build/bench_media [--particles N] [--threads T]
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "pass1_hmcr/pass1_solver.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

const char* const kScenes[] = {
    "media/dusty-kitchen/dusty-kitchen.gltf", "media/hazy-office/hazy-office.gltf",
    "media/wine-glass/wine-glass.gltf",       "stress/albedo-099/albedo-099.gltf",
    "stress/dense-fog/dense-fog.gltf",        "stress/fog-through-mirror/fog-through-mirror.gltf",
    "stress/thin-beam/thin-beam.gltf"};

SceneDescription withoutMedia(SceneDescription d) {
  d.media.clear();
  d.sceneMedium = kVacuum;
  for (Material& m : d.materials) m.interiorMedium = kVacuum;
  return d;
}

size_t nonFinite(const Pass1Solution& s) {
  size_t bad = 0;
  for (const Rgb& v : s.radiosity) bad += !std::isfinite(sumComponents(v));
  for (const Rgb& v : s.volumePower) bad += !std::isfinite(sumComponents(v));
  for (const Link& l : s.links.all()) bad += !std::isfinite(sumComponents(l.power));
  return bad;
}

void row(const char* name, const char* variant, const RenderScene& scene, const Pass1Settings& settings) {
  const auto start = std::chrono::steady_clock::now();
  const Pass1Solution s = solvePass1(scene, settings);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Pass1Statistics& st = s.statistics;
  size_t volumeLeaves = 0, volumeLinks = 0;
  for (const VolumeElement& e : s.volumes.elements()) volumeLeaves += e.isLeaf();
  for (const Link& l : s.links.all()) volumeLinks += l.receiver.kind() == ElementKind::Volume;
  const double balance = (st.emittedPower - st.absorbedPower - st.escapedPower - st.unshotPower) / st.emittedPower;
  std::printf("| %s | %s | %zu | %zu (%zu leaves) | %zu (%zu to volumes) | %.1f | %.1f | %.2f | %u/%u | %.1f%% | %.1f%% "
              "| %.1e | %zu |\n",
              name, variant, s.hierarchy.elements().size(), s.volumes.size(), volumeLeaves, s.links.size(), volumeLinks,
              double(s.bytesUsed()) / 1e6, double(st.memoryPeak) / 1e6, seconds, st.incrementalIterations,
              st.iterations, 100 * st.absorbedInMediaPower / st.emittedPower, 100 * st.escapedPower / st.emittedPower,
              balance, nonFinite(s));
  std::fflush(stdout);
}

}  // namespace
}  // namespace twopass

int main(int argc, char** argv) {
  using namespace twopass;
  uint64_t particles = 1'000'000;
  int threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--particles")) particles = std::strtoull(argv[i + 1], nullptr, 10);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
  }
  std::unique_ptr<tbb::global_control> control;
  if (threads > 0)
    control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  Pass1Settings settings;
  settings.particles = particles;
  std::printf("pass 1, %llu particles, seed %llu\n\n", static_cast<unsigned long long>(particles),
              static_cast<unsigned long long>(settings.seed));
  std::printf("| scene | media | surface elements | volume elements | links | solution MB | peak MB | s | incr/iter | "
              "absorbed in media | escaped | balance | non-finite |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const char* name : kScenes) {
    const SceneDescription description = loadGltfScene(std::string(TWOPASS_SOURCE_DIR "/scenes/") + name);
    {
      const RenderScene scene{SceneDescription(description)};
      row(name, "with", scene, settings);
    }
    const RenderScene plain(withoutMedia(description));
    row(name, "removed", plain, settings);
  }
  return 0;
}
