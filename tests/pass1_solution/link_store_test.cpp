// LinkStore::merge, which sorts, merges and caps in parallel ranges of receivers: the same
// bits as the serial merge it replaced (a stable sort of the deposits, one merge, the cap
// receiver by receiver), and the same for any thread count, with enough receivers for
// hundreds of ranges.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstring>

#include "core/rng.h"
#include "pass1_solution/link_store.h"

namespace twopass {
namespace {

uint64_t keyOf(ElementId receiver, ElementId source) { return (uint64_t(receiver.bits) << 32) | source.bits; }
bool less(const Link& a, const Link& b) {
  const uint64_t ka = keyOf(a.receiver, a.source), kb = keyOf(b.receiver, b.source);
  return ka != kb ? ka < kb : a.flags < b.flags;
}

// Sources are surface elements 0..1023 in a binary tree (parent (i - 1) / 2); 0 is the root.
ElementId parentOf(ElementId id) {
  if (id.index() == 0) return {};
  return ElementId::make(ElementKind::Surface, (id.index() - 1) / 2);
}

// The serial merge LinkStore used before (commit 3778f44), as the reference.
void referenceMerge(std::vector<Link>& links, std::vector<LinkDeposit> deposits, float keep, float fresh,
                    uint32_t cap, uint64_t& lifted) {
  std::stable_sort(deposits.begin(), deposits.end(), [](const LinkDeposit& a, const LinkDeposit& b) {
    const uint64_t ka = keyOf(a.receiver, a.source), kb = keyOf(b.receiver, b.source);
    return ka != kb ? ka < kb : a.flags < b.flags;
  });
  std::vector<Link> added;
  for (const LinkDeposit& d : deposits) {
    if (!added.empty() && added.back().receiver == d.receiver && added.back().source == d.source &&
        added.back().flags == d.flags) {
      added.back().power += d.power;
      ++added.back().hits;
    } else {
      added.push_back(Link{d.receiver, d.source, d.power, 1, d.flags});
    }
  }
  for (Link& l : added) l.power *= fresh;
  std::vector<Link> merged;
  size_t i = 0, j = 0;
  while (i < links.size() || j < added.size()) {
    if (j == added.size() || (i < links.size() && less(links[i], added[j]))) {
      merged.push_back(links[i++]);
      merged.back().power *= keep;
    } else if (i == links.size() || less(added[j], links[i])) {
      merged.push_back(added[j++]);
    } else {
      Link l = links[i++];
      l.power = l.power * keep + added[j].power;
      l.hits += added[j++].hits;
      merged.push_back(l);
    }
  }
  links.clear();
  for (size_t start = 0; start < merged.size();) {
    size_t end = start;
    while (end < merged.size() && merged[end].receiver == merged[start].receiver) ++end;
    std::vector<Link> group(merged.begin() + long(start), merged.begin() + long(end));
    while (group.size() > cap) {
      size_t weakest = group.size();
      float weakestPower = kInfinity;
      for (size_t k = 0; k < group.size(); ++k)
        if (sumComponents(group[k].power) < weakestPower && parentOf(group[k].source).valid())
          weakest = k, weakestPower = sumComponents(group[k].power);
      if (weakest == group.size()) break;
      Link up = group[weakest];
      group.erase(group.begin() + long(weakest));
      up.source = parentOf(up.source);
      ++lifted;
      auto same = std::find_if(group.begin(), group.end(),
                               [&](const Link& l) { return l.source == up.source && l.flags == up.flags; });
      if (same != group.end()) same->power += up.power, same->hits += up.hits;
      else group.insert(std::upper_bound(group.begin(), group.end(), up, less), up);
    }
    links.insert(links.end(), group.begin(), group.end());
    start = end;
  }
}

// Three iterations of deposits: 40,000 receivers, sources concentrated on a few per receiver
// (so links repeat and the cap of 6 lifts many), powers with many distinct bits.
std::vector<std::vector<LinkDeposit>> iterations() {
  std::vector<std::vector<LinkDeposit>> all(3);
  for (uint32_t it = 0; it < 3; ++it)
    for (uint64_t k = 0; k < 300'000; ++k) {
      RandomStream random(7, it, k);
      const uint32_t receiver = uint32_t(random.next1D() * 40'000);
      const uint32_t source = 1023 - uint32_t(std::pow(random.next1D(), 3.0f) * 1000);
      const Vec2 p = random.next2D();
      all[it].push_back({ElementId::make(ElementKind::Surface, receiver), ElementId::make(ElementKind::Surface, source),
                         Rgb(p.x, p.y, p.x * p.y), uint8_t(random.next1D() < 0.1f ? kLinkSpecular : 0)});
    }
  return all;
}

bool sameBits(const std::vector<Link>& a, const std::vector<Link>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if (a[k].receiver != b[k].receiver || a[k].source != b[k].source || a[k].hits != b[k].hits ||
        a[k].flags != b[k].flags || std::memcmp(&a[k].power, &b[k].power, sizeof(Rgb)) != 0)
      return false;
  return true;
}

TEST(LinkStoreMerge, GivesTheSerialMergesBitsOnAnyThreadCount) {
  const auto deposits = iterations();
  // Incremental (1, 1), then regular running averages.
  const float keep[3] = {1.0f, 0.5f, 2.0f / 3.0f}, fresh[3] = {1.0f, 0.5f, 1.0f / 3.0f};
  std::vector<Link> reference;
  uint64_t lifted = 0;
  for (size_t it = 0; it < 3; ++it) referenceMerge(reference, deposits[it], keep[it], fresh[it], 6, lifted);
  ASSERT_GT(lifted, 10'000u);
  ASSERT_GT(reference.size(), 100'000u);
  for (size_t threads : {1, 2, 3}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    LinkStore store;
    for (size_t it = 0; it < 3; ++it) {
      std::vector<LinkDeposit> copy = deposits[it];
      store.merge(copy, keep[it], fresh[it], 6, parentOf);
    }
    EXPECT_TRUE(sameBits(store.all(), reference)) << threads << " threads";
    EXPECT_EQ(store.mergedIntoParents(), lifted) << threads << " threads";
  }
}

}  // namespace
}  // namespace twopass
