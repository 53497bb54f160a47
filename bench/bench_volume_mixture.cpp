// The gather mixture at points in media (pass2_gather/volume_mixture.h; results in
// bench/MEDIA.md, "The mixture at points in media"):
//  - per scene, after a pass 1 of N particles: volume elements, those with tables, entries
//    per receiver (mean, max) by source kind, bytes and the build time of the tables;
//  - on the dusty kitchen, at points along its sunbeam: the variance of a one-sample estimate
//    of the in-scattered radiance towards the `doorway` camera, integral of p(wo, wi) L1(wi),
//    with L1 pass 1's own radiance field (along wi: the volume leaves' in-scattered radiance
//    times the transmittance, leaf by leaf exactly, then the transmitted B_r / pi of the first
//    surface hit; emission and the sun left out, as next-event estimation counts them), under
//    phase-function sampling alone, under the mixture at several phase shares and with the
//    share learned for the point's chain head (pass2_gather/volume_learning.h).
//
//     build/bench_volume_mixture [--particles N] [--samples M] [--threads T]
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "core/sampling.h"
#include "media/homogeneous_medium.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/volume_learning.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

const float kShares[] = {1.0f, 0.9f, 0.75f, 0.5f, 0.3f, 0.1f};

const char* const kScenes[] = {"media/dusty-kitchen/dusty-kitchen.gltf", "stress/thin-beam/thin-beam.gltf",
                               "media/hazy-office/hazy-office.gltf", "stress/dense-fog/dense-fog.gltf"};

void tableRow(const char* name, const RenderScene& scene, const Pass1Solution& s) {
  (void)scene;
  const GatherMixture surfaces(s);
  const auto start = std::chrono::steady_clock::now();
  const VolumeMixture volumes(s, surfaces);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  size_t leaves = 0, leavesWithChain = 0, maxEntries = 0, kinds[3] = {0, 0, 0}, links = 0;
  for (const Link& l : s.links.all()) links += l.receiver.kind() == ElementKind::Volume;
  VolumeSources chain;
  double chainEntries = 0;
  for (uint32_t v = 0; v < s.volumes.size(); ++v) {
    const ElementId id = ElementId::make(ElementKind::Volume, v);
    const auto entries = volumes.entriesOf(id);
    maxEntries = std::max(maxEntries, entries.size());
    for (const VolumeMixtureEntry& e : entries) ++kinds[std::min(int(e.source.kind()), 2)];
    if (!s.volumes.elements()[v].isLeaf()) continue;
    ++leaves;
    volumes.sourcesAt(id, chain);
    if (chain.empty()) continue;
    ++leavesWithChain;
    for (int r = 0; r < chain.count; ++r)
      chainEntries += chain.receivers[size_t(r)].surfaceCount + chain.receivers[size_t(r)].volumeCount;
  }
  const size_t receivers = volumes.receiverCount();
  std::printf("| %s | %zu (%zu leaves) | %zu | %zu | %.1f / %zu | %zu / %zu / %zu | %zu of %zu, %.0f | %.1f | %.2f |\n",
              name, s.volumes.size(), leaves, links, receivers,
              receivers ? double(volumes.entryCount()) / double(receivers) : 0.0, maxEntries, kinds[0], kinds[1],
              kinds[2], leavesWithChain, leaves, leavesWithChain ? chainEntries / double(leavesWithChain) : 0.0,
              double(volumes.bytesUsed()) / 1e3, ms);
}

// One-sample estimates of the in-scattered radiance towards `viewer` at x, one row per
// point: mean and relative variance (variance / mean^2 of one sample) per phase share, and the
// variance relative to phase sampling alone, summed over the points in `ratioSums`.
void varianceAt(const RenderScene& scene, const GatherMixture& mixture, MediumIndex medium, Vec3 x, Vec3 viewer,
                uint32_t samples, uint64_t key, std::vector<double>& ratioSums) {
  const HomogeneousMediumModel model(scene.description().media[medium]);
  const Vec3 wo = normalize(viewer - x);
  VolumeSources sources;
  mixture.volumeSourcesAt(mixture.volumeLeafAt(medium, x), sources);
  size_t entries = 0;
  for (int r = 0; r < sources.count; ++r)
    entries += sources.receivers[size_t(r)].surfaceCount + sources.receivers[size_t(r)].volumeCount;
  std::printf("| (%.2f, %.2f, %.2f) | %zu |", x.x, x.y, x.z, entries);
  {
    // The links along the chain by source kind (usable or not: lights and emission too)
    // against sigma_s x the mean over the sphere of pass 1's radiance from surfaces and from
    // volume elements (the same quantity, W/(m^3 sr), if the links were dense and exact).
    const Pass1Solution& sol = mixture.solution();
    double byKind[4] = {0, 0, 0, 0};
    for (ElementId id = mixture.volumeLeafAt(medium, x); id.valid(); id = sol.parentOf(id))
      for (const Link& l : sol.links.arrivingAt(id))
        byKind[int(l.source.kind())] += luminance(l.power) * 0.25 * kInvPi / sol.volumes.elements()[id.index()].volume();
    double surfaceMean = 0, volumeMean = 0;
    RandomStream rng(0x6d65616e, key, 0);
    constexpr int kDirections = 4000;
    for (int i = 0; i < kDirections; ++i) {
      const Vec3 d = sampleUniformSphere(rng.next2D());
      const float volumes = firstPassRadianceInMedium(scene, mixture, medium, x, d, false);
      surfaceMean += (firstPassRadianceInMedium(scene, mixture, medium, x, d, true) - volumes) / kDirections;
      volumeMean += volumes / kDirections;
    }
    const double sigmaS = luminance(scene.description().media[medium].sigmaS);
    std::printf(" %.3g / %.3g / %.3g | %.3g / %.3g |", byKind[0] + byKind[1], byKind[2], byKind[3], sigmaS * surfaceMean,
                sigmaS * volumeMean);
  }
  double phaseOnly = 0;
  for (size_t k = 0; k <= std::size(kShares); ++k) {
    // The last column: the share learned for the point's chain head (volume_learning.h).
    const float share = k < std::size(kShares) ? kShares[k] : sources.adaptiveShare;
    double sum = 0, sum2 = 0;
    for (uint32_t i = 0; i < samples; ++i) {
      RandomStream rng(0x766d6978, key, i);
      const float uTechnique = rng.next1D(), uChoice = rng.next1D();
      const Vec2 uDirection = rng.next2D();
      MediumDirectionSample s;
      if (!mixture.sampleVolumeDirection(sources, model, x, wo, share, uTechnique, uChoice, uDirection, &s)) continue;
      const std::optional<Hit> hit = scene.intersect(Ray{x, s.direction});
      ElementId target;
      float distance = 0, absCos = 0;
      if (hit) {
        const Vec3 n = scene.triangleNormal(hit->triangle);
        target = mixture.targetAt(hit->triangle, hit->b1, hit->b2, dot(s.direction, n) < 0.0f);
        distance = hit->t;
        absCos = std::fabs(dot(n, s.direction));
      }
      if (s.fromLinks && !s.link.countsWith(target, distance)) continue;  // a hidden point: value 0
      const float pdf = mixture.volumeDirectionPdf(sources, model, x, wo, s.direction, share, target, distance, absCos);
      if (!(pdf > 0.0f) || !std::isfinite(pdf)) continue;
      const double f =
          double(model.phase(wo, s.direction)) * firstPassRadianceInMedium(scene, mixture, medium, x, s.direction) / pdf;
      sum += f;
      sum2 += f * f;
    }
    const double mean = sum / samples, variance = sum2 / samples - mean * mean;
    if (k == 0) phaseOnly = variance;
    if (phaseOnly > 0) ratioSums[k] = variance / phaseOnly;
    std::printf(" %.4g, %.3f |", mean, mean > 0 ? variance / (mean * mean) : 0.0);
    if (k == std::size(kShares)) std::printf(" %.2f |", double(share));
  }
  std::printf("\n");
}

// Points: the given ones, the centres of the `count` volume leaves with links of highest
// in-scattered radiance (the beams), and `count` leaves with links spread over the medium.
void varianceTable(const char* name, const RenderScene& scene, const GatherMixture& mixture, std::vector<Vec3> points,
                   size_t count, uint32_t samples) {
  const Pass1Solution& s = mixture.solution();
  const SceneDescription& d = scene.description();
  MediumIndex medium = d.sceneMedium;
  if (medium == kVacuum)
    for (MediumIndex m = 0; m < d.media.size() && medium == kVacuum; ++m)
      if (s.volumes.rootOf(m) != kNoIndex) medium = m;
  std::vector<uint32_t> leaves;  // with links in their chain
  VolumeSources chain;
  for (uint32_t v = 0; v < s.volumes.size(); ++v) {
    if (!s.volumes.elements()[v].isLeaf() || s.volumes.elements()[v].medium != medium) continue;
    mixture.volumeSourcesAt(ElementId::make(ElementKind::Volume, v), chain);
    if (!chain.empty()) leaves.push_back(v);
  }
  std::vector<uint32_t> byRadiance = leaves;
  std::stable_sort(byRadiance.begin(), byRadiance.end(), [&](uint32_t a, uint32_t b) {
    return luminance(s.inScatteredRadiance(a)) > luminance(s.inScatteredRadiance(b));
  });
  for (size_t i = 0; i < std::min(count, byRadiance.size()); ++i)
    points.push_back(s.volumes.elements()[byRadiance[i]].centre());
  // And as many spread over the medium (every k-th leaf in arena order).
  for (size_t i = 0; i < count && !leaves.empty(); ++i)
    points.push_back(s.volumes.elements()[leaves[(2 * i + 1) * leaves.size() / (2 * count)]].centre());
  const Vec3 viewer = d.cameras.empty() ? s.volumes.elements()[s.volumes.rootOf(medium)].centre() : d.cameras[0].position;
  std::printf("\n%s, towards camera %s:\n\n| point | links in chain | links: surfaces / volumes / lights | "
              "sigma_s mean L1: surfaces / volumes | phase only: mean, rel. variance |", name,
              d.cameras.empty() ? "(none: the medium's centre)" : d.cameras[0].name.c_str());
  for (size_t k = 1; k < std::size(kShares); ++k) std::printf(" share %.2f |", double(kShares[k]));
  std::printf(" learned share | it |\n| --- | ---: | ---: | ---: | ---: |");
  for (size_t k = 1; k <= std::size(kShares) + 1; ++k) std::printf(" ---: |");
  std::printf("\n");
  std::vector<double> ratioSums(std::size(kShares) + 1, 0.0), ratios(std::size(kShares) + 1);
  double bestSum = 0;  // the best share at each point
  for (size_t i = 0; i < points.size(); ++i) {
    std::fill(ratios.begin(), ratios.end(), 0.0);
    varianceAt(scene, mixture, medium, points[i], viewer, samples, i, ratios);
    for (size_t k = 0; k < ratios.size(); ++k) ratioSums[k] += ratios[k];
    bestSum += *std::min_element(ratios.begin(), ratios.end() - 1);
  }
  std::printf("| mean variance / phase only's | | | | 1 |");
  for (size_t k = 1; k <= std::size(kShares); ++k) std::printf(" %.3f |", ratioSums[k] / double(points.size()));
  std::printf(" |\n\nThe best share at each point: %.3f of phase sampling's variance on average.\n",
              bestSum / double(points.size()));
}

}  // namespace
}  // namespace twopass

int main(int argc, char** argv) {
  using namespace twopass;
  uint64_t particles = 1'000'000;
  uint32_t samples = 200'000;
  int threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--particles")) particles = std::strtoull(argv[i + 1], nullptr, 10);
    else if (!std::strcmp(argv[i], "--samples")) samples = uint32_t(std::strtoul(argv[i + 1], nullptr, 10));
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  Pass1Settings settings;
  settings.particles = particles;
  std::printf("| scene | volume elements | links to volumes | receivers with tables | entries per receiver (mean / max) | "
              "sources: surface / cluster / volume | leaves with a chain, its entries (mean) | kB | build ms |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  std::vector<std::unique_ptr<RenderScene>> scenes;
  std::vector<std::unique_ptr<Pass1Solution>> solutions;
  for (const char* name : kScenes) {
    scenes.push_back(std::make_unique<RenderScene>(loadGltfScene(std::string(TWOPASS_SOURCE_DIR "/scenes/") + name)));
    solutions.push_back(std::make_unique<Pass1Solution>(solvePass1(*scenes.back(), settings)));
    tableRow(name, *scenes.back(), *solutions.back());
  }
  // The dusty kitchen's sunbeam from the window's centre along the sun, then its brightest leaves.
  const Vec3 window(1.7f, 1.6f, 0.0f), sun(0.3422f, -0.4067f, 0.8470f);
  for (size_t i = 0; i < std::size(kScenes); ++i) {
    GatherMixture mixture(*solutions[i]);
    const auto start = std::chrono::steady_clock::now();
    learnMediumShares(*scenes[i], mixture);
    const double learnMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const VolumeMixture::ChainHeads chains = mixture.volumeMixture().chainHeads();
    size_t below = 0;
    VolumeSources head;
    for (const ElementId h : chains.heads) {
      mixture.volumeSourcesAt(h, head);
      below += head.adaptiveShare < 1.0f;
    }
    std::printf("\n%s: shares learned in %.0f ms, %zu of %zu heads below 1\n", kScenes[i], learnMs, below,
                chains.heads.size());
    std::vector<Vec3> points;
    if (i == 0)
      for (const float along : {0.5f, 1.2f, 1.9f}) points.push_back(window + sun * along);
    varianceTable(kScenes[i], *scenes[i], mixture, points, 4, samples);
  }
  return 0;
}
