// The link mixture of pass 2 (METHOD.md section 2): at a gathering point on leaf e, the
// links arriving at e and its ancestors give each source element a probability in
// proportion to the irradiance it delivered; a gather direction is drawn with probability
// alpha from the cosine lobe, otherwise towards a uniform point of a source chosen by
// those probabilities.
//
// Which links count (decided here, see linkWeight):
//  - links from punctual lights are left out: all their power is direct light, which
//    next-event estimation counts;
//  - links flagged kLinkSpecular are left out: their light arrives through a mirror or
//    glass, not from the direction of the source, so aiming at the source would miss it
//    (caustics are found by the cosine share);
//  - a surface source that both emits and reflects carries emitted and reflected power in
//    one link; only the reflected share counts, reflected B / total B of the source
//    (area averages for clusters). A pure emitter (albedo 0) thus gets probability 0.
// These choices only shape the sampling density; the estimator divides by the exact
// mixture pdf, so none of them biases the result.
//
// The pdf of a direction (solid angle), with z the FIRST surface the ray hits:
//   alpha * p_cos + (1 - alpha) * sum over sources S containing z of P_S d^2 / (A_S |cos_z|).
// This is the pdf in the measure of first-hit points: a link sample whose point y is
// hidden behind another surface is a sample of a hidden point with zero contribution (the
// tracer rejects it), not a sample of the occluder. So the directions' pdf integrates to
// alpha + (1 - alpha) * (share of link samples whose point is visible), which is 1 when
// every source is fully visible.
//
// Memory: every leaf's table repeats the links of its ancestors (merged by source): on the
// kitchen scene at 1M particles ~100 entries per leaf, 80 MB for 50k leaves, eight times
// the solution itself. Per-receiver tables sampled in two steps (receiver on the chain by
// total weight, then a link) would remove the repetition at a higher pdf cost.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/math.h"
#include "pass1_hmcr/pass1_solution.h"

namespace twopass {

struct MixtureEntry {
  ElementId source;       // surface element or cluster
  float probability = 0;  // P_S, over the entries of one leaf (sums to 1)
  float cdf = 0;          // cumulative probability up to and including this entry
  float inverseArea = 0;  // 1 / A_S
};

class GatherMixture {
 public:
  // Builds the table of every leaf (both sides) in parallel; deterministic.
  explicit GatherMixture(const Pass1Solution& solution);

  const Pass1Solution& solution() const { return *solution_; }

  // The entries of a leaf, sorted by source id; empty for an invalid id or a leaf without
  // usable links (the gather then samples the cosine lobe only).
  std::span<const MixtureEntry> entriesOf(ElementId leaf) const;

  // The link share of the mixture actually used at a leaf: alpha, or 1 when it has no links.
  static float bsdfShare(std::span<const MixtureEntry> entries, float alpha) {
    return entries.empty() ? 1.0f : alpha;
  }

  // The entry chosen by u in [0, 1).
  static const MixtureEntry& pick(std::span<const MixtureEntry> entries, float u);

  // Sum over the sources containing `hitLeaf` (the leaf, its ancestor elements and, for
  // front sides, its clusters) of P_S / A_S: the link pdf in area measure at the hit.
  float areaDensityAt(std::span<const MixtureEntry> entries, ElementId hitLeaf) const;

  // Solid-angle link pdf for a first hit at `hitLeaf`, `distance` away, |cos| at the hit.
  float linkPdf(std::span<const MixtureEntry> entries, ElementId hitLeaf, float distance, float absCosHit) const;

  // Whether `hitLeaf` lies in the region of `source` (its subtree, side included).
  bool contains(ElementId source, ElementId hitLeaf) const;

  // The weight a link gets before normalization (0: left out): luminance of its power
  // times the reflected share of its source, over the receiver's area.
  float linkWeight(const Link& link, ElementId receiver) const;

  size_t entryCount() const { return entries_.size(); }
  size_t bytesUsed() const {
    return entries_.capacity() * sizeof(MixtureEntry) + offsets_.capacity() * 4 + clusterShare_.capacity() * 4;
  }

 private:
  // Ancestors of a leaf that can be link sources, the leaf first. Returns the count.
  int regionChain(ElementId leaf, ElementId* out, int capacity) const;
  float reflectedShare(ElementId source) const;

  const Pass1Solution* solution_;
  std::vector<uint32_t> offsets_;  // per surface element: [offsets_[e], offsets_[e + 1])
  std::vector<MixtureEntry> entries_;
  std::vector<float> clusterShare_;  // reflected / total radiosity per cluster
};

}  // namespace twopass
