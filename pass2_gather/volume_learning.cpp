#include "pass2_gather/volume_learning.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "core/sampling.h"
#include "media/homogeneous_medium.h"
#include "pass2_gather/gather_mixture.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

using L = VolumeLearning;

constexpr int kCandidates = 17;  // shares from kMinShare to 1
constexpr float candidateShare(int k) { return L::kMinShare + (1.0f - L::kMinShare) * float(k) / float(kCandidates - 1); }

struct Moments {
  std::array<double, kCandidates> second{};  // sum of f^2 / (q p_a)
  double mean = 0;                           // sum of f / q
  uint32_t samples = 0;
};

struct FirstHit {
  std::optional<Hit> hit;
  ElementId target;
  float absCos = 0;
};

FirstHit firstHit(const RenderScene& scene, const GatherMixture& mixture, Vec3 x, Vec3 d) {
  FirstHit out;
  out.hit = scene.intersect(Ray{x, d});
  if (!out.hit) return out;
  const Vec3 n = scene.triangleNormal(out.hit->triangle);
  out.target = mixture.targetAt(out.hit->triangle, out.hit->b1, out.hit->b2, dot(d, n) < 0.0f);
  out.absCos = std::fabs(dot(n, d));
  return out;
}

float radianceAlong(const RenderScene& scene, const GatherMixture& mixture, MediumIndex medium, Vec3 x, Vec3 d,
                    const FirstHit& first, bool withSurfaces) {
  const Pass1Solution& s = mixture.solution();
  const HomogeneousMedium& m = scene.description().media[medium];
  const float tHit = first.hit ? first.hit->t : kInfinity;
  const float sigmaT = luminance(m.sigmaT());
  const uint32_t root = s.volumes.rootOf(medium);
  float radiance = 0.0f, t = 0.0f;
  while (root != kNoIndex && t < tHit) {
    const Vec3 p = x + d * (t + 1e-5f);
    const VolumeElement& r = s.volumes.elements()[root];
    if (p.x < r.lower.x || p.y < r.lower.y || p.z < r.lower.z || p.x > r.upper.x || p.y > r.upper.y || p.z > r.upper.z)
      break;
    const uint32_t leaf = s.volumes.leafContaining(root, p);
    const VolumeElement& box = s.volumes.elements()[leaf];
    float exit = kInfinity;
    for (int a = 0; a < 3; ++a)
      if (d[a] != 0.0f) exit = std::min(exit, ((d[a] > 0 ? box.upper[a] : box.lower[a]) - x[a]) / d[a]);
    const float end = std::min(std::max(exit, t + 1e-5f), tHit);
    const float j = luminance(s.inScatteredRadiance(leaf));
    radiance += sigmaT > 0 ? j * (std::exp(-sigmaT * t) - std::exp(-sigmaT * end)) / sigmaT : j * (end - t);
    t = end;
  }
  if (!first.hit || !withSurfaces || !mixture.onDiffusePatch(first.target)) return radiance;
  return radiance + std::exp(-sigmaT * tHit) * luminance(mixture.reflectedRadiosityOf(first.target)) * kInvPi;
}

// The share (as a level) minimizing the modelled variance x cost of the head's samples.
uint32_t bestLevel(const Moments& m) {
  if (m.samples == 0 || !(m.mean > 0)) return 255;
  const double n = m.samples, mean = m.mean / n;
  auto costOf = [&](int k) {
    const float a = candidateShare(k);
    const double work = a < 1.0f ? 1.0 + L::kLinkPdfCost + (1.0 - a) * L::kLinkSampleCost : 1.0;
    return std::max(m.second[size_t(k)] / n - mean * mean, 0.0) * work;
  };
  int best = kCandidates - 1;
  for (int k = 0; k < kCandidates - 1; ++k)
    if (costOf(k) < costOf(best)) best = k;
  if (best != kCandidates - 1 && !(costOf(best) < (1.0 - L::kMargin) * costOf(kCandidates - 1))) best = kCandidates - 1;
  return uint32_t(std::lround(candidateShare(best) * 255.0f));
}

}  // namespace

float firstPassRadianceInMedium(const RenderScene& scene, const GatherMixture& mixture, MediumIndex medium, Vec3 x,
                                Vec3 d, bool withSurfaces) {
  return radianceAlong(scene, mixture, medium, x, d, firstHit(scene, mixture, x, d), withSurfaces);
}

void learnMediumShares(const RenderScene& scene, GatherMixture& mixture) {
  VolumeMixture& tables = mixture.mutableVolumeMixture();
  const VolumeMixture::ChainHeads chains = tables.chainHeads();
  const std::vector<VolumeElement>& volumes = mixture.solution().volumes.elements();
  const size_t headCount = chains.heads.size();
  std::vector<double> headVolume(headCount, 0.0);
  double total = 0;
  for (size_t i = 0; i < headCount; ++i) {
    for (uint32_t k = chains.firstLeaf[i]; k < chains.firstLeaf[i + 1]; ++k) headVolume[i] += volumes[chains.leaves[k]].volume();
    total += headVolume[i];
  }
  if (!(total > 0)) return;
  // Heads too small for kMinPoints of the budget learn together: a head joins the first
  // receiver up its chain (itself included) at least that large, and its points are drawn
  // with those of the other heads joining it, each with its own chain's mixture.
  const double groupVolume = double(L::kMinPoints) * total / double(L::kPointBudget);
  std::vector<uint32_t> keyOf(headCount);
  for (size_t i = 0; i < headCount; ++i) {
    ElementId id = chains.heads[i];
    while (volumes[id.index()].volume() < groupVolume && tables.chainNext(id).valid()) id = tables.chainNext(id);
    keyOf[i] = id.index();
  }
  std::vector<uint32_t> order(headCount);
  for (size_t i = 0; i < headCount; ++i) order[i] = uint32_t(i);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return keyOf[a] < keyOf[b]; });
  std::vector<uint32_t> groupBegin;  // into order
  for (size_t i = 0; i < headCount; ++i)
    if (i == 0 || keyOf[order[i]] != keyOf[order[i - 1]]) groupBegin.push_back(uint32_t(i));
  groupBegin.push_back(uint32_t(headCount));
  std::vector<uint32_t> level(groupBegin.size() - 1, 255);
  const GatherMixture& gather = mixture;
  tbb::parallel_for(size_t(0), level.size(), [&](size_t g) {
    double groupTotal = 0;
    for (uint32_t n = groupBegin[g]; n < groupBegin[g + 1]; ++n) groupTotal += headVolume[order[n]];
    const double byVolume = std::floor(double(L::kPointBudget) * groupTotal / total);
    if (byVolume < double(L::kMinPoints)) return;  // keeps share 1: the learning stays within budget
    const uint32_t points = uint32_t(std::min(byVolume, double(L::kMaxPoints)));
    Moments m;
    VolumeSources sources;
    HomogeneousMediumModel model(scene.description().media[volumes[chains.heads[order[groupBegin[g]]].index()].medium]);
    uint32_t member = groupBegin[g], sourcesMember = kNoIndex, k = chains.firstLeaf[order[member]];
    double below = 0;
    for (uint32_t j = 0; j < points; ++j) {
      RandomStream rng(L::kSeed, keyOf[order[groupBegin[g]]], j);
      // Leaves stratified by volume over the group's heads (the draws ascend: one walk).
      const double target = (double(j) + rng.next1D()) / points * groupTotal;
      for (;;) {
        const bool last = k + 1 >= chains.firstLeaf[order[member] + 1] && member + 1 >= groupBegin[g + 1];
        if (last || below + volumes[chains.leaves[k]].volume() > target) break;
        below += volumes[chains.leaves[k]].volume();
        if (++k >= chains.firstLeaf[order[member] + 1]) k = chains.firstLeaf[order[++member]];
      }
      const ElementId head = chains.heads[order[member]];
      const MediumIndex medium = volumes[head.index()].medium;
      if (sourcesMember != member) {
        tables.sourcesAt(head, sources);  // every leaf of the head has this chain
        model = HomogeneousMediumModel(scene.description().media[medium]);
        sourcesMember = member;
      }
      const Vec3 x = mixture.solution().volumes.pointIn(chains.leaves[k], {rng.next1D(), rng.next1D(), rng.next1D()});
      for (uint32_t s = 0; s < L::kDirectionsPerPoint; ++s) {
        ++m.samples;
        const Vec3 wo = sampleUniformSphere(rng.next2D());
        const float uTechnique = rng.next1D(), uChoice = rng.next1D();
        const Vec2 uDirection = rng.next2D();
        MediumDirectionSample sample;
        if (!tables.sampleDirection(gather, sources, model, x, wo, L::kLearningShare, uTechnique, uChoice, uDirection,
                                    &sample))
          continue;
        const FirstHit hit = firstHit(scene, gather, x, sample.direction);
        const float distance = hit.hit ? hit.hit->t : 0.0f;
        if (sample.fromLinks && !sample.link.countsWith(hit.target, distance)) continue;  // value 0
        const float phase = model.phase(wo, sample.direction);
        const float link = tables.linkPdf(gather, sources, x, sample.direction, hit.target, distance, hit.absCos);
        const float q = L::kLearningShare * phase + (1.0f - L::kLearningShare) * link;
        if (!(q > 0.0f) || !std::isfinite(q)) continue;
        const float f = phase * radianceAlong(scene, gather, medium, x, sample.direction, hit, true);
        if (!(f > 0.0f) || !std::isfinite(f)) continue;
        m.mean += double(f) / q;
        for (int c = 0; c < kCandidates; ++c) {
          const float a = candidateShare(c);
          m.second[size_t(c)] += double(f) * f / (double(q) * (a * phase + (1.0f - a) * link));
        }
      }
    }
    level[g] = bestLevel(m);
  });
  for (size_t g = 0; g + 1 < groupBegin.size(); ++g)
    for (uint32_t n = groupBegin[g]; n < groupBegin[g + 1]; ++n) tables.setShareLevel(chains.heads[order[n]], level[g]);
}

}  // namespace twopass
