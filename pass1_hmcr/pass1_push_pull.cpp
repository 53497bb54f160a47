#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "pass1_hmcr/solver_state.h"

namespace twopass::pass1detail {

// Returns the deposits made at e and below (all iterations); ORs the patch activity flags of
// e and below into `activity` and sets their source marks.
uint64_t Solver::pushPullElement(uint32_t e, Rgb fromCluster, Phase phase, float keep, float fresh, double totals[4],
                                 uint8_t& activity) {
  auto noteActivity = [&] {
    sourceMarks_[e] = !isBlack(unshot_[e]);
    const bool lit = !isBlack(sol_.radiosity[e]) || !isBlack(sol_.irradiance[e]);
    activity |= uint8_t((sourceMarks_[e] ? PatchActivity::kUnshot : 0) | (lit ? PatchActivity::kLit : 0));
  };
  const SurfaceElement element = sol_.hierarchy.elements()[e];
  const float area = element.area;
  received_[e] = Rgb64{};
  if (element.isLeaf()) {
    // The patch tree's share from the hits inside the leaf (deposit_mix.h); the clusters'
    // uniformly.
    const Rgb irradiance = fromCluster + mix_.leafIrradiance(sol_.hierarchy, e);
    mix_.clear(e);
    const Patch& patch = sol_.hierarchy.patches()[element.patch];
    const Rgb reflected = patch.albedo * irradiance;
    totals[0] += double(area) * sumComponents(irradiance - reflected);
    totals[1] += double(area) * sumComponents(reflected);
    if (phase == Phase::Incremental) {
      sol_.radiosity[e] += reflected;
      sol_.irradiance[e] += irradiance;
      unshot_[e] = reflected;
    } else {
      const Rgb estimate = emissionOf(e) + reflected;
      totals[2] += double(area) * std::fabs(sumComponents(estimate - sol_.radiosity[e]));
      totals[3] += double(area) * sumComponents(sol_.radiosity[e]);
      sol_.radiosity[e] = sol_.radiosity[e] * keep + estimate * fresh;
      sol_.irradiance[e] = sol_.irradiance[e] * keep + irradiance * fresh;
      unshot_[e] = sol_.radiosity[e];
    }
    noteActivity();
    return hits_[e];
  }
  // Push down, then pull the area averages back up (children have a quarter of the area).
  Rgb b{0.0f}, h{0.0f}, u{0.0f};
  uint64_t childHits[4], hits = hits_[e];
  for (uint32_t k = 0; k < 4; ++k) {
    const uint32_t c = element.firstChild + k;
    childHits[k] = pushPullElement(c, fromCluster, phase, keep, fresh, totals, activity);
    hits += childHits[k];
    b += sol_.radiosity[c];
    h += sol_.irradiance[c];
    u += unshot_[c];
  }
  sol_.radiosity[e] = b * 0.25f;
  sol_.irradiance[e] = h * 0.25f;
  unshot_[e] = u * 0.25f;
  noteActivity();
  // Discontinuity test on leaf children: a child whose irradiance differs from the mean of
  // its siblings by more than 3 standard errors (of the siblings' pooled deposits) and by a transfer
  // worth refining (A pi rho dH >= eps Phi_max) is split, so the boundary gets finer.
  const float mean = luminance(h * 0.25f);
  const float rho = luminance(sol_.hierarchy.patches()[element.patch].albedo);
  const float childArea = area * 0.25f;
  const uint64_t siblingHits = childHits[0] + childHits[1] + childHits[2] + childHits[3];
  if (childArea * 0.25f >= minArea_)
    for (uint32_t k = 0; k < 4; ++k) {
      const uint32_t c = element.firstChild + k;
      if (!sol_.hierarchy.elements()[c].isLeaf()) continue;
      const float difference = std::fabs(luminance(sol_.irradiance[c]) - mean);
      // Under "the siblings are equal" each would hold a quarter of their deposits.
      const float noise = mean / std::sqrt(std::max(1.0f, 0.25f * float(siblingHits)));
      if (difference > 3.0f * noise && childArea * kPi * rho * difference >= splitBudget_) splitMarks_[c] = 1;
    }
  return hits;
}

void Solver::splitAtDiscontinuities() {
  // In element order, so the arena grows the same way for any thread count.
  const uint32_t count = uint32_t(sol_.hierarchy.elements().size());
  forEachMarked(splitMarks_, count, [&](uint32_t e) {
    splitMarks_[e] = 0;
    if (!sol_.hierarchy.elements()[e].isLeaf() || !maySplit(e)) return;
    subdivide(e);
    sol_.hierarchy.mutableElements()[e].gradientSplit = 1;
    activity_.touch(sol_.hierarchy.elements()[e].patch);  // its new interior element takes fresh averages
  });
}

void Solver::pushPull(Phase phase, double regularWeight, double newWeight) {
  ElementHierarchy& h = sol_.hierarchy;
  // Only the patches that received, directly or through a cluster above, and those whose
  // values change without a deposit (active_sets.h): the rest would keep their bits.
  clusters_.touchReceivingPatches(h, activity_);
  activity_.takeVisits(phase == Phase::Incremental ? PatchActivity::kUnshot
                                                   : PatchActivity::kUnshot | PatchActivity::kLit,
                       visited_);
  // Clusters top-down: their irradiance reaches every member patch's front side (+0 below
  // clusters that received nothing; irradianceOf memoises each cluster once an iteration).
  fromCluster_.assign(visited_.size(), Rgb(0.0f));
  if (!clusters_.receivedClusters().empty())
    for (size_t i = 0; i < visited_.size(); ++i) {
      const uint32_t c = h.clusterOfPatch(visited_[i]);
      if (c != kNoIndex) fromCluster_[i] = clusters_.irradianceOf(h, c);
    }
  clusters_.endIteration();
  const float keep = float(regularWeight / (regularWeight + newWeight));
  const float fresh = float(newWeight / (regularWeight + newWeight));
  totals_.assign(visited_.size() * 4, 0.0);
  mix_.resolve(h, received_);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, visited_.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      const uint32_t p = visited_[i];
      if (!h.patches()[p].diffuse) continue;
      uint8_t activity = 0;
      pushPullElement(p, fromCluster_[i], phase, keep, fresh, &totals_[4 * i], activity);
      const uint32_t back = h.rootOf(p, true);
      if (back != kNoIndex)
        pushPullElement(back, Rgb(0.0f), phase, keep, fresh, &totals_[4 * i], activity);
      activity_.setFlags(p, activity);
    }
  });
  activity_.commit(visited_);
  // Summed in patch order: the same bits for any thread count (the patches not visited
  // would add +0).
  absorbedDiffuse_ = reflected_ = deviation_ = reference_ = 0;
  for (size_t i = 0; i < visited_.size(); ++i) {
    absorbedDiffuse_ += totals_[4 * i];
    reflected_ += totals_[4 * i + 1];
    deviation_ += totals_[4 * i + 2];
    reference_ += totals_[4 * i + 3];
  }
}

}  // namespace twopass::pass1detail
