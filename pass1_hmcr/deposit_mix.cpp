#include "pass1_hmcr/deposit_mix.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <utility>

namespace twopass {

void DepositMix::grow(size_t elementCount, size_t capacity) {
  if (inside_.size() >= elementCount) return;
  // Once to the arena's capacity, not by doubling: on the country kitchen the second
  // iteration's reallocation and copy of four 1M-entry arrays cost 60 ms.
  if (inside_.capacity() < elementCount) {
    capacity = std::max(capacity, elementCount);
    inside_.reserve(capacity), stopped_.reserve(capacity), sum_.reserve(capacity), cover_.reserve(capacity);
  }
  inside_.resize(elementCount, 0);
  stopped_.resize(elementCount, 0);
  sum_.resize(elementCount, Rgb64{});
  cover_.resize(elementCount, Rgb64{});
}

void DepositMix::resolve(const ElementHierarchy& h, const std::vector<Rgb64>& received) {
  const auto& elements = h.elements();
  const auto& patches = h.patches();
  grow(elements.size(), elements.capacity());
  // Calls f on every element from the root down to the leaf holding uv.
  auto walk = [&](const Pending& p, auto&& f) {
    const bool isQuad = patches[elements[p.root].patch].isQuad;
    Vec2 st = p.uv;
    uint32_t e = p.root;
    for (;;) {
      f(e);
      if (elements[e].isLeaf()) return;
      e = elements[e].firstChild + uint32_t(ElementHierarchy::childContaining(isQuad, st));
    }
  };
  // Each patch side's tree on its own (a walk never leaves its root's tree), its deposits in
  // their given order: every element's sums in the same order as one serial pass, so the same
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
      for (size_t i = begin; i < end; ++i) {
        const Pending& p = pending_[byRoot[i].second];
        ++stopped_[p.stop];
        walk(p, [&](uint32_t e) { ++inside_[e]; });
      }
      for (size_t i = begin; i < end; ++i) {
        const Pending& p = pending_[byRoot[i].second];
        const Rgb64& power = received[p.stop];
        const double scale = double(inside_[p.stop]) / (double(elements[p.stop].area) * double(stopped_[p.stop]));
        const Rgb64 density{power.r * scale, power.g * scale, power.b * scale};
        bool covering = false;  // from the stop element down
        walk(p, [&](uint32_t e) {
          covering = covering || e == p.stop;
          for (Rgb64* s : {&sum_[e], covering ? &cover_[e] : nullptr})
            if (s) s->r += density.r, s->g += density.g, s->b += density.b;
        });
      }
    }
  });
  pending_.clear();
}

Rgb DepositMix::treeScale(const ElementHierarchy& h, uint32_t root, const std::vector<Rgb64>& received) const {
  const auto& elements = h.elements();
  Rgb64 deposited, mixed;
  auto visit = [&](auto&& self, uint32_t e, Rgb fallback) -> void {
    const Rgb own = densityOr(e, fallback);
    deposited.r += received[e].r, deposited.g += received[e].g, deposited.b += received[e].b;
    if (elements[e].isLeaf()) {
      const double area = elements[e].area;
      mixed.r += area * own.x, mixed.g += area * own.y, mixed.b += area * own.z;
      return;
    }
    for (uint32_t k = 0; k < 4; ++k) self(self, elements[e].firstChild + k, coveringOr(e, fallback));
  };
  visit(visit, root, Rgb(0.0f));
  auto ratio = [](double a, double b) { return b > 0 ? float(a / b) : 0.0f; };
  return {ratio(deposited.r, mixed.r), ratio(deposited.g, mixed.g), ratio(deposited.b, mixed.b)};
}

}  // namespace twopass
