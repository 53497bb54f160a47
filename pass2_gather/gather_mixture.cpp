#include "pass2_gather/gather_mixture.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace twopass {

namespace {

// Deeper than any element tree (levels stop at the minimum area) plus cluster BVH.
constexpr int kMaxChain = 160;

// Reflected shares below this are float rounding of B - E (a float holds ~7 digits).
constexpr float kNegligibleShare = 1e-5f;

bool isBackSide(const Pass1Solution& s, ElementId id) {
  return id.valid() && id.kind() == ElementKind::Surface && s.hierarchy.elements()[id.index()].backSide;
}

}  // namespace

GatherMixture::GatherMixture(const Pass1Solution& solution) : solution_(&solution) {
  const ElementHierarchy& h = solution.hierarchy;
  // Reflected share of each cluster: area-weighted over its member patches' front roots.
  const std::vector<Cluster>& clusters = h.clusters();
  clusterShare_.assign(clusters.size(), 0.0f);
  {
    const std::vector<uint32_t>& order = h.clusterPatchOrder();
    std::vector<double> total(order.size() + 1, 0.0), reflected(order.size() + 1, 0.0);
    for (size_t i = 0; i < order.size(); ++i) {
      const uint32_t patch = order[i];
      const float area = h.patches()[patch].area;
      const ElementId root = ElementId::make(ElementKind::Surface, patch);
      total[i + 1] = total[i] + double(area) * luminance(solution.radiosityOf(root));
      reflected[i + 1] = reflected[i] + double(area) * luminance(solution.reflectedRadiosityOf(root));
    }
    for (size_t c = 0; c < clusters.size(); ++c) {
      const size_t a = clusters[c].firstPatch, b = a + clusters[c].patchCount;
      const double t = total[b] - total[a];
      const float share = t > 0 ? float((reflected[b] - reflected[a]) / t) : 0.0f;
      clusterShare_[c] = share > kNegligibleShare ? share : 0.0f;
    }
  }

  const std::vector<SurfaceElement>& elements = h.elements();
  const size_t count = elements.size();
  auto isGatherLeaf = [&](size_t e) { return elements[e].isLeaf() && h.patches()[elements[e].patch].diffuse; };

  // Collects the merged, normalized entries of one leaf into `out` (sorted by source).
  auto build = [&](uint32_t e, std::vector<LinkView>& views, std::vector<MixtureEntry>& out) {
    out.clear();
    const ElementId leaf = ElementId::make(ElementKind::Surface, e);
    solution.linksArriving(leaf, views);
    for (const LinkView& v : views) {
      const float w = linkWeight(*v.link, v.receiver);
      if (w > 0) out.push_back({v.link->source, w, 0, 0});
    }
    std::sort(out.begin(), out.end(),
              [](const MixtureEntry& a, const MixtureEntry& b) { return a.source.bits < b.source.bits; });
    size_t unique = 0;
    for (size_t i = 0; i < out.size(); ++i) {
      if (unique > 0 && out[unique - 1].source == out[i].source) out[unique - 1].probability += out[i].probability;
      else out[unique++] = out[i];
    }
    out.resize(unique);
    double sum = 0;
    for (const MixtureEntry& m : out) sum += m.probability;
    double running = 0;
    for (MixtureEntry& m : out) {
      m.probability = float(m.probability / sum);
      running += m.probability;
      m.cdf = float(running);
      m.inverseArea = 1.0f / solution.sourceArea(m.source);
    }
    if (!out.empty()) out.back().cdf = 1.0f;
  };

  std::vector<uint32_t> sizes(count, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 256), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<LinkView> views;
    std::vector<MixtureEntry> entries;
    for (size_t e = r.begin(); e < r.end(); ++e)
      if (isGatherLeaf(e)) {
        build(uint32_t(e), views, entries);
        sizes[e] = uint32_t(entries.size());
      }
  });
  offsets_.assign(count + 1, 0);
  for (size_t e = 0; e < count; ++e) offsets_[e + 1] = offsets_[e] + sizes[e];
  entries_.resize(offsets_[count]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 256), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<LinkView> views;
    std::vector<MixtureEntry> entries;
    for (size_t e = r.begin(); e < r.end(); ++e)
      if (sizes[e] > 0) {
        build(uint32_t(e), views, entries);
        std::copy(entries.begin(), entries.end(), entries_.begin() + long(offsets_[e]));
      }
  });
}

float GatherMixture::reflectedShare(ElementId source) const {
  if (source.kind() == ElementKind::Surface) {
    const float total = luminance(solution_->radiosityOf(source));
    const float share = total > 0 ? luminance(solution_->reflectedRadiosityOf(source)) / total : 0.0f;
    // B = E + rho H is stored rounded: a black emitter's B - E is rounding noise, not light.
    return share > kNegligibleShare ? share : 0.0f;
  }
  if (source.kind() == ElementKind::Cluster) return clusterShare_[source.index()];
  return 0.0f;  // punctual lights (direct light only) and volume elements (not handled)
}

float GatherMixture::linkWeight(const Link& link, ElementId receiver) const {
  if (link.flags & kLinkSpecular) return 0.0f;
  if (!link.source.valid()) return 0.0f;
  const ElementKind kind = link.source.kind();
  if (kind != ElementKind::Surface && kind != ElementKind::Cluster) return 0.0f;
  if (!(solution_->sourceArea(link.source) > 0)) return 0.0f;
  const float receiverArea = solution_->sourceArea(receiver);
  if (!(receiverArea > 0)) return 0.0f;
  const float w = luminance(link.power) * reflectedShare(link.source) / receiverArea;
  return w > 0 && std::isfinite(w) ? w : 0.0f;
}

std::span<const MixtureEntry> GatherMixture::entriesOf(ElementId leaf) const {
  if (!leaf.valid() || leaf.kind() != ElementKind::Surface || leaf.index() + 1 >= offsets_.size()) return {};
  const uint32_t a = offsets_[leaf.index()], b = offsets_[leaf.index() + 1];
  return {entries_.data() + a, entries_.data() + b};
}

const MixtureEntry& GatherMixture::pick(std::span<const MixtureEntry> entries, float u) {
  auto it = std::upper_bound(entries.begin(), entries.end(), u,
                             [](float value, const MixtureEntry& m) { return value < m.cdf; });
  if (it == entries.end()) --it;
  return *it;
}

int GatherMixture::regionChain(ElementId leaf, ElementId* out, int capacity) const {
  int n = 0;
  const bool back = isBackSide(*solution_, leaf);
  for (ElementId id = leaf; id.valid() && n < capacity; id = solution_->parentOf(id)) {
    // Clusters hold front sides only: a back side is never inside one.
    if (back && id.kind() == ElementKind::Cluster) break;
    out[n++] = id;
  }
  return n;
}

bool GatherMixture::contains(ElementId source, ElementId hitLeaf) const {
  ElementId chain[kMaxChain];
  const int n = regionChain(hitLeaf, chain, kMaxChain);
  for (int i = 0; i < n; ++i)
    if (chain[i] == source) return true;
  return false;
}

float GatherMixture::areaDensityAt(std::span<const MixtureEntry> entries, ElementId hitLeaf) const {
  if (entries.empty() || !hitLeaf.valid()) return 0.0f;
  ElementId chain[kMaxChain];
  const int n = regionChain(hitLeaf, chain, kMaxChain);
  float density = 0;
  for (int i = 0; i < n; ++i) {
    auto it = std::lower_bound(entries.begin(), entries.end(), chain[i].bits,
                               [](const MixtureEntry& m, uint32_t bits) { return m.source.bits < bits; });
    if (it != entries.end() && it->source == chain[i]) density += it->probability * it->inverseArea;
  }
  return density;
}

float GatherMixture::linkPdf(std::span<const MixtureEntry> entries, ElementId hitLeaf, float distance,
                             float absCosHit) const {
  const float density = areaDensityAt(entries, hitLeaf);
  if (density == 0.0f) return 0.0f;
  if (!(absCosHit > 0.0f)) return kInfinity;  // grazing: the sample's weight is 0
  return density * distance * distance / absCosHit;
}

}  // namespace twopass
