#include "pass1_hmcr/deposit_mix.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <utility>

namespace twopass {

void DepositMix::grow(size_t elementCount, size_t capacity) {
  if (power_.size() >= elementCount) return;
  // Once to the arena's capacity, not by doubling: on the country kitchen the second
  // iteration's reallocation and copy of 1M-entry arrays cost tens of ms.
  if (power_.capacity() < elementCount) {
    capacity = std::max(capacity, elementCount);
    stopped_.reserve(capacity), power_.reserve(capacity);
  }
  stopped_.resize(elementCount, 0);
  power_.resize(elementCount, Rgb64{});
}

void DepositMix::resolve(const ElementHierarchy& h, const std::vector<Rgb64>& received) {
  const auto& elements = h.elements();
  const auto& patches = h.patches();
  grow(elements.size(), elements.capacity());
  auto leafHolding = [&](const Pending& p) {
    const bool isQuad = patches[elements[p.root].patch].isQuad;
    Vec2 st = p.uv;  // from the root down to the leaf holding the hit
    uint32_t e = p.root;
    while (!elements[e].isLeaf()) e = elements[e].firstChild + uint32_t(ElementHierarchy::childContaining(isQuad, st));
    return e;
  };
  // Each patch side's tree on its own (a hit never leaves its root's tree), its deposits in
  // their given order: every leaf's sum in the same order as one serial pass, so the same
  // bits for any thread count.
  std::vector<std::pair<uint32_t, uint32_t>> byRoot(pending_.size());  // (root, deposit)
  tbb::parallel_for(size_t(0), pending_.size(), [&](size_t i) { byRoot[i] = {pending_[i].root, uint32_t(i)}; });
  tbb::parallel_sort(byRoot.begin(), byRoot.end());
  std::vector<size_t> treeStarts;
  for (size_t i = 0; i < byRoot.size(); ++i)
    if (i == 0 || byRoot[i].first != byRoot[i - 1].first) treeStarts.push_back(i);
  treeStarts.push_back(byRoot.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, treeStarts.size() - 1, 16), [&](const tbb::blocked_range<size_t>& trees) {
    for (size_t t = trees.begin(); t < trees.end(); ++t) {
      const size_t begin = treeStarts[t], end = treeStarts[t + 1];
      for (size_t i = begin; i < end; ++i) ++stopped_[pending_[byRoot[i].second].stop];
      for (size_t i = begin; i < end; ++i) {
        const Pending& p = pending_[byRoot[i].second];
        const Rgb64& pooled = received[p.stop];
        const double share = 1.0 / double(stopped_[p.stop]);
        Rgb64& sum = power_[leafHolding(p)];
        sum.r += pooled.r * share, sum.g += pooled.g * share, sum.b += pooled.b * share;
      }
      for (size_t i = begin; i < end; ++i) stopped_[pending_[byRoot[i].second].stop] = 0;
    }
  });
  pending_.clear();
}

}  // namespace twopass
