#include "pass2_gather/mixture_learning.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "core/sampling.h"
#include "materials/bsdf.h"
#include "pass2_gather/gather_mixture.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

using L = MixtureLearning;

constexpr int kCandidates = 17;  // shares from kMinShare to 1; the moment is flat near its minimum
constexpr float candidateShare(int k) { return L::kMinShare + (1.0f - L::kMinShare) * float(k) / float(kCandidates - 1); }
// Mirrors and glass followed after a gather hit before pass 1's value is read.
constexpr int kMaxSpecularBounces = 4;

struct Moments {
  std::array<double, kCandidates> second{};  // sum of g^2 / (q p_a)
  std::array<double, kCandidates> weight{};  // sum of p_bsdf^2 / (q p_a) over hits: the step's squared weight
  double mean = 0;                           // sum of g / q
  uint32_t samples = 0;
};

// Pass 1's reflected radiosity (luminance) around a leaf, over the smallest ancestor of at
// least `minArea`: a leaf's own value holds the noise of its few particles, which the link
// pdf follows too, so read alone it would make the links look better than they are.
float smoothedReflected(const GatherMixture& mixture, ElementId leaf, float minArea) {
  const ElementHierarchy& h = mixture.solution().hierarchy;
  const std::vector<SurfaceElement>& elements = h.elements();
  uint32_t e = leaf.index();
  while (elements[e].area < minArea && elements[e].parent != kNoIndex) e = elements[e].parent;
  float area = elements[e].area;
  ElementId region = ElementId::make(ElementKind::Surface, e);
  // Patches smaller than that (a million-triangle mesh): the clusters around the front side.
  if (area < minArea && !elements[e].backSide) {
    uint32_t c = h.clusterOfPatch(elements[e].patch);
    while (c != kNoIndex && h.clusters()[c].area < minArea && h.clusters()[c].parent != kNoIndex) c = h.clusters()[c].parent;
    if (c != kNoIndex && h.clusters()[c].area > area) {
      region = ElementId::make(ElementKind::Cluster, c);
      area = h.clusters()[c].area;
    }
  }
  return area > 0 ? float(mixture.reflectedPower(region)) / area : 0.0f;
}

// Pass 1's radiance (luminance) along a gather ray whose first hit is `hit` and `target`:
// the (smoothed) reflected radiosity of a diffuse hit over pi, or, through mirrors and glass,
// that of the diffuse point they lead to. Emission is left out: next-event estimation finds it
// (the gather's share of it is MIS-weighted down).
float firstPassRadiance(const RenderScene& scene, const GatherMixture& mixture, Ray ray, Hit hit, ElementId target,
                        float minArea, RandomStream& rng) {
  if (mixture.onDiffusePatch(target)) return smoothedReflected(mixture, target, minArea) * kInvPi;
  float throughput = 1.0f;
  for (int bounce = 0; bounce < kMaxSpecularBounces; ++bounce) {
    const SurfacePoint point = scene.surfacePoint(ray, hit);
    const Material& material = scene.description().materials[point.material];
    const Bsdf bsdf(material.kind, scene.baseColor(point), material.ior, point.shadingNormal, point.geometricNormal);
    if (!bsdf.isSpecular()) {
      const ElementId leaf = mixture.leafAt(point.triangle, hit.b1, hit.b2, point.frontFace);
      return leaf.valid() ? throughput * smoothedReflected(mixture, leaf, minArea) * kInvPi : 0.0f;
    }
    const float uLobe = rng.next1D();
    const std::optional<BsdfSample> s = bsdf.sample(-ray.direction, uLobe, rng.next2D(), TransportMode::Radiance);
    if (!s) return 0.0f;
    throughput *= luminance(s->weight);
    ray = Ray{scene.spawnRayOrigin(point, s->direction), s->direction};
    const std::optional<Hit> next = scene.intersect(ray);
    if (!next) return 0.0f;
    hit = *next;
  }
  return 0.0f;
}

// One learning sample at a point of the head: its value and both pdfs into `m`.
void learnOne(const RenderScene& scene, const GatherMixture& mixture, const GatherSources& sources,
              const SurfacePoint& point, Vec3 normal, float minArea, RandomStream& rng, Moments& m) {
  ++m.samples;
  const float uTechnique = rng.next1D(), uSourceChoice = rng.next1D();
  const Vec2 uDirection = rng.next2D();
  const bool linkSample = !(uTechnique < L::kLearningShare);
  Vec3 direction, target;
  ElementId targetLeaf;
  if (!linkSample) {
    direction = Frame(normal).toWorld(sampleCosineHemisphere(uDirection));
  } else {
    const float u = (uTechnique - L::kLearningShare) / (1.0f - L::kLearningShare);
    if (!mixture.samplePoint(mixture.pickSource(sources, u), uSourceChoice, uDirection, &target, &targetLeaf)) return;
    const Vec3 toTarget = target - point.position;
    const float d = length(toTarget);
    if (!(d > 0.0f)) return;
    direction = toTarget / d;
  }
  const float cosine = dot(direction, normal);
  if (!(cosine > 0.0f)) return;  // below the surface: value 0
  const Ray ray{scene.spawnRayOrigin(point, direction), direction};
  const std::optional<Hit> hit = scene.intersect(ray);
  if (!hit) return;
  const Vec3 hitNormal = scene.triangleNormal(hit->triangle);
  const bool frontFace = dot(direction, hitNormal) < 0.0f;
  const ElementId hitTarget = mixture.targetAt(hit->triangle, hit->b1, hit->b2, frontFace);
  if (linkSample) {  // the render's rule: a hidden point is a sample of value 0
    const float expected = length(target - ray.origin);
    if (!(std::fabs(hit->t - expected) <= 1e-3f * expected + 1e-6f) || !(hitTarget == targetLeaf)) return;
  }
  const float bsdfPdf = cosine * kInvPi;
  const float linkPdf = mixture.linkPdf(sources, hitTarget, hit->t, std::fabs(dot(hitNormal, direction)));
  const float q = L::kLearningShare * bsdfPdf + (1.0f - L::kLearningShare) * linkPdf;
  if (!(q > 0.0f) || !std::isfinite(q)) return;
  for (int k = 0; k < kCandidates; ++k) {
    const float a = candidateShare(k);
    m.weight[size_t(k)] += double(bsdfPdf) * bsdfPdf / (double(q) * (a * bsdfPdf + (1.0f - a) * linkPdf));
  }
  const float g = bsdfPdf * firstPassRadiance(scene, mixture, ray, *hit, hitTarget, minArea, rng);
  if (!(g > 0.0f) || !std::isfinite(g)) return;
  m.mean += double(g) / q;
  for (int k = 0; k < kCandidates; ++k) {
    const float a = candidateShare(k);
    m.second[size_t(k)] += double(g) * g / (double(q) * (a * bsdfPdf + (1.0f - a) * linkPdf));
  }
}

// The share (as a level) minimizing the modelled variance x cost of the head's samples.
uint32_t bestLevel(const Moments& m) {
  if (m.samples == 0 || !(m.mean > 0)) return MixtureLearning::kShareLevels;
  const double n = m.samples, mean = m.mean / n;
  auto costOf = [&](int k) {
    const float a = candidateShare(k);
    const double work = a < 1.0f ? 1.0 + L::kLinkPdfCost + (1.0 - a) * L::kLinkSampleCost : 1.0;
    return (m.second[size_t(k)] / n + (L::kPathNoise * m.weight[size_t(k)] / n - L::kMeanWeight) * mean * mean) * work;
  };
  int best = kCandidates - 1;
  for (int k = 0; k < kCandidates - 1; ++k)
    if (costOf(k) < costOf(best)) best = k;
  if (best != kCandidates - 1 && !(costOf(best) < (1.0 - L::kMargin) * costOf(kCandidates - 1))) best = kCandidates - 1;
  return uint32_t(std::lround(candidateShare(best) * float(MixtureLearning::kShareLevels)));
}

}  // namespace

void learnGatherShares(const RenderScene& scene, GatherMixture& mixture) {
  const GatherMixture::ChainHeads chains = mixture.chainHeads();
  const ElementHierarchy& h = mixture.solution().hierarchy;
  const GatherMixture& tables = mixture;
  const size_t headCount = chains.heads.size();
  std::vector<double> areas(headCount, 0.0);
  double totalArea = 0;
  for (size_t i = 0; i < headCount; ++i) {
    for (uint32_t k = chains.firstLeaf[i]; k < chains.firstLeaf[i + 1]; ++k) areas[i] += h.elements()[chains.leaves[k]].area;
    totalArea += areas[i];
  }
  if (!(totalArea > 0)) return;
  // Heads too small for kMinPoints of the budget learn together: a head joins the first
  // receiver up its chain (itself included) at least that large; its leaves are then drawn
  // with those of the other heads that join it, each point with its own chain's mixture.
  const float groupArea = float(double(L::kMinPoints) * totalArea / double(L::kPointBudget));
  std::vector<uint32_t> keyOf(headCount);
  for (size_t i = 0; i < headCount; ++i) {
    ElementId id = chains.heads[i];
    while (mixture.solution().sourceArea(id) < groupArea && tables.chainNext(id).valid()) id = tables.chainNext(id);
    keyOf[i] = id.bits;
  }
  std::vector<uint32_t> order(headCount);
  for (size_t i = 0; i < headCount; ++i) order[i] = uint32_t(i);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return keyOf[a] < keyOf[b]; });
  std::vector<uint32_t> groupBegin;  // into order
  for (size_t i = 0; i < headCount; ++i)
    if (i == 0 || keyOf[order[i]] != keyOf[order[i - 1]]) groupBegin.push_back(uint32_t(i));
  groupBegin.push_back(uint32_t(headCount));
  // The area over which pass 1's values hold about kHitsPerValue particles (if spread evenly).
  const uint64_t particles = std::max<uint64_t>(mixture.solution().statistics.particles, 1);
  const float minArea = float(double(L::kHitsPerValue) * h.totalDiffuseArea() / double(particles));
  std::vector<uint32_t> groupLevel(groupBegin.size() - 1, MixtureLearning::kShareLevels);
  tbb::parallel_for(size_t(0), groupLevel.size(), [&](size_t g) {
    double area = 0;
    for (uint32_t m = groupBegin[g]; m < groupBegin[g + 1]; ++m) area += areas[order[m]];
    if (!(area > 0)) return;
    // A group still too small (its chain ends below the size: a back side, say) keeps share 1,
    // so that the learning never takes more than the budget.
    const double byArea = std::floor(double(L::kPointBudget) * area / totalArea);
    if (byArea < double(L::kMinPoints)) return;
    const uint32_t points = uint32_t(std::min(byArea, double(L::kMaxPoints)));
    Moments moments;
    GatherSources sources;
    uint32_t sourcesMember = kNoIndex;  // the head (in order) whose mixture `sources` is
    // Points stratified by area over the group's leaves (the draws ascend: one walk).
    uint32_t member = groupBegin[g], k = chains.firstLeaf[order[member]];
    double below = 0;
    for (uint32_t j = 0; j < points; ++j) {
      RandomStream rng(L::kSeed, keyOf[order[groupBegin[g]]], j);
      const double target = (double(j) + rng.next1D()) / points * area;
      for (;;) {
        const bool lastLeaf = k + 1 >= chains.firstLeaf[order[member] + 1] && member + 1 >= groupBegin[g + 1];
        if (lastLeaf || below + h.elements()[chains.leaves[k]].area > target) break;
        below += h.elements()[chains.leaves[k]].area;
        if (++k >= chains.firstLeaf[order[member] + 1]) k = chains.firstLeaf[order[++member]];
      }
      const uint32_t e = chains.leaves[k];
      const ElementId leaf = ElementId::make(ElementKind::Surface, e);
      // Leaves of one head share its mixture: look it up once per head.
      if (sourcesMember != member) {
        tables.sourcesAt(leaf, sources);
        sourcesMember = member;
      }
      if (sources.empty()) continue;
      const SurfaceElement& element = h.elements()[e];
      const Patch& patch = h.patches()[element.patch];
      Vec2 st = rng.next2D();
      if (!patch.isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
      SurfacePoint point;
      point.position = h.elementPoint(e, st);
      point.triangle = patch.triangles[0];  // either triangle of a quad: the same plane
      point.geometricNormal = scene.triangleNormal(point.triangle);
      point.shadingNormal = point.geometricNormal;
      point.frontFace = element.backSide == 0;
      const Vec3 normal = h.elementNormal(e);
      for (uint32_t d = 0; d < L::kDirectionsPerPoint; ++d) learnOne(scene, tables, sources, point, normal, minArea, rng, moments);
    }
    groupLevel[g] = bestLevel(moments);
  });
  for (size_t g = 0; g + 1 < groupBegin.size(); ++g)
    for (uint32_t m = groupBegin[g]; m < groupBegin[g + 1]; ++m) mixture.setShareLevel(chains.heads[order[m]], groupLevel[g]);
}

}  // namespace twopass
