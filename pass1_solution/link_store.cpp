#include "pass1_solution/link_store.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

namespace twopass {
namespace {

uint64_t linkKey(ElementId receiver, ElementId source) { return (uint64_t(receiver.bits) << 32) | source.bits; }

bool linkLess(const Link& a, const Link& b) {
  const uint64_t ka = linkKey(a.receiver, a.source), kb = linkKey(b.receiver, b.source);
  return ka != kb ? ka < kb : a.flags < b.flags;
}

// The deposits' sort key and their given order: sorting by both gives what a stable sort by
// the key alone gives, with a parallel sort.
struct DepositOrder {
  uint64_t link;   // linkKey
  uint64_t order;  // flags above the deposit's index
  bool operator<(const DepositOrder& o) const { return link != o.link ? link < o.link : order < o.order; }
};
constexpr int kFlagShift = 48;

// Splits [0, size) into about `pieces` ranges, each boundary moved forward to where
// sameGroup(i - 1, i) is false, so no group straddles two ranges. Returns the boundaries.
template <typename SameGroup>
std::vector<size_t> groupBoundaries(size_t size, size_t pieces, SameGroup sameGroup) {
  std::vector<size_t> bounds{0};
  for (size_t k = 1; k < pieces; ++k) {
    size_t at = std::max(bounds.back(), size * k / pieces);
    while (at > 0 && at < size && sameGroup(at - 1, at)) ++at;
    if (at > bounds.back() && at < size) bounds.push_back(at);
  }
  bounds.push_back(size);
  return bounds;
}

// Concatenates per-range results in range order, copying in parallel.
std::vector<Link> concatenate(const std::vector<std::vector<Link>>& parts) {
  std::vector<size_t> offsets(parts.size() + 1, 0);
  for (size_t k = 0; k < parts.size(); ++k) offsets[k + 1] = offsets[k] + parts[k].size();
  std::vector<Link> all(offsets.back());
  tbb::parallel_for(size_t(0), parts.size(),
                    [&](size_t k) { std::copy(parts[k].begin(), parts[k].end(), all.begin() + long(offsets[k])); });
  return all;
}

// Work split into this many ranges at most, whatever the thread count: the results do not
// depend on it (every range ends at a group's end).
constexpr size_t kRanges = 256;
constexpr size_t kMinRange = 4096;

size_t rangesFor(size_t size) { return std::clamp<size_t>(size / kMinRange, 1, kRanges); }

}  // namespace

void LinkStore::merge(std::vector<LinkDeposit>& deposits, float keepWeight, float newWeight, uint32_t maxPerReceiver,
                      const std::function<ElementId(ElementId)>& parentOf) {
  // Deposits of one link are summed in their given (particle) order.
  std::vector<DepositOrder> order(deposits.size());
  tbb::parallel_for(size_t(0), deposits.size(), [&](size_t i) {
    const LinkDeposit& d = deposits[i];
    order[i] = {linkKey(d.receiver, d.source), (uint64_t(d.flags) << kFlagShift) | i};
  });
  tbb::parallel_sort(order.begin(), order.end());
  auto sameLink = [&](size_t a, size_t b) {
    return order[a].link == order[b].link && (order[a].order >> kFlagShift) == (order[b].order >> kFlagShift);
  };
  const std::vector<size_t> freshBounds = groupBoundaries(order.size(), rangesFor(order.size()), sameLink);
  std::vector<std::vector<Link>> freshParts(freshBounds.size() - 1);
  tbb::parallel_for(size_t(0), freshParts.size(), [&](size_t k) {
    std::vector<Link>& part = freshParts[k];
    for (size_t i = freshBounds[k]; i < freshBounds[k + 1]; ++i) {
      const LinkDeposit& d = deposits[order[i].order & ((uint64_t(1) << kFlagShift) - 1)];
      if (i > freshBounds[k] && sameLink(i - 1, i)) {
        part.back().power += d.power;
        ++part.back().hits;
      } else {
        part.push_back(Link{d.receiver, d.source, d.power, 1, d.flags});
      }
    }
    for (Link& l : part) l.power *= newWeight;
  });
  const std::vector<Link> fresh = concatenate(freshParts);
  freshParts.clear();

  // Receiver ranges cut at receivers taken evenly from both arrays, merged and capped each on
  // its own: a receiver's links depend only on its own old and new links.
  std::vector<uint32_t> cuts;
  const size_t pieces = std::max(rangesFor(links_.size()), rangesFor(fresh.size()));
  for (size_t k = 1; k < pieces; ++k) {
    if (!links_.empty()) cuts.push_back(links_[links_.size() * k / pieces].receiver.bits);
    if (!fresh.empty()) cuts.push_back(fresh[fresh.size() * k / pieces].receiver.bits);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  auto firstAtOrAfter = [](const std::vector<Link>& links, uint32_t receiver) {
    return size_t(std::lower_bound(links.begin(), links.end(), receiver,
                                   [](const Link& l, uint32_t r) { return l.receiver.bits < r; }) -
                  links.begin());
  };
  std::vector<std::vector<Link>> parts(cuts.size() + 1);
  std::vector<uint64_t> lifted(parts.size(), 0);
  tbb::parallel_for(size_t(0), parts.size(), [&](size_t k) {
    const size_t oldBegin = k == 0 ? 0 : firstAtOrAfter(links_, cuts[k - 1]);
    const size_t oldEnd = k == cuts.size() ? links_.size() : firstAtOrAfter(links_, cuts[k]);
    const size_t newBegin = k == 0 ? 0 : firstAtOrAfter(fresh, cuts[k - 1]);
    const size_t newEnd = k == cuts.size() ? fresh.size() : firstAtOrAfter(fresh, cuts[k]);
    std::vector<Link> merged;
    merged.reserve(oldEnd - oldBegin + newEnd - newBegin);
    size_t i = oldBegin, j = newBegin;
    while (i < oldEnd || j < newEnd) {
      if (j == newEnd || (i < oldEnd && linkLess(links_[i], fresh[j]))) {
        merged.push_back(links_[i++]);
        merged.back().power *= keepWeight;
      } else if (i == oldEnd || linkLess(fresh[j], links_[i])) {
        merged.push_back(fresh[j++]);
      } else {
        Link l = links_[i++];
        l.power = l.power * keepWeight + fresh[j].power;
        l.hits += fresh[j++].hits;
        merged.push_back(l);
      }
    }
    // Enforce the cap receiver by receiver.
    std::vector<Link>& out = parts[k];
    out.reserve(merged.size());
    std::vector<Link> group;
    for (size_t start = 0; start < merged.size();) {
      size_t end = start;
      while (end < merged.size() && merged[end].receiver == merged[start].receiver) ++end;
      if (end - start > maxPerReceiver) {
        group.assign(merged.begin() + long(start), merged.begin() + long(end));
        lifted[k] += enforceCap(group, maxPerReceiver, parentOf);
        out.insert(out.end(), group.begin(), group.end());
      } else {
        out.insert(out.end(), merged.begin() + long(start), merged.begin() + long(end));
      }
      start = end;
    }
  });
  links_ = concatenate(parts);
  for (uint64_t n : lifted) mergedIntoParents_ += n;
}

uint64_t LinkStore::enforceCap(std::vector<Link>& group, uint32_t maxPerReceiver,
                               const std::function<ElementId(ElementId)>& parentOf) {
  uint64_t lifts = 0;
  // Lift the weakest liftable link to its source's parent and merge it with a link already
  // there; repeat. Sources that cannot be lifted (roots, lights) stay as they are.
  while (group.size() > maxPerReceiver) {
    size_t weakest = group.size();
    float weakestPower = kInfinity;
    for (size_t k = 0; k < group.size(); ++k) {
      const float p = sumComponents(group[k].power);
      if (p < weakestPower && parentOf(group[k].source).valid()) {
        weakest = k;
        weakestPower = p;
      }
    }
    if (weakest == group.size()) break;
    Link lifted = group[weakest];
    group.erase(group.begin() + long(weakest));
    lifted.source = parentOf(lifted.source);
    ++lifts;
    auto same = std::find_if(group.begin(), group.end(), [&](const Link& l) {
      return l.source == lifted.source && l.flags == lifted.flags;
    });
    if (same != group.end()) {
      same->power += lifted.power;
      same->hits += lifted.hits;
    } else {
      group.insert(std::upper_bound(group.begin(), group.end(), lifted, linkLess), lifted);
    }
  }
  return lifts;
}

std::span<const Link> LinkStore::arrivingAt(ElementId receiver) const {
  auto lower = std::lower_bound(links_.begin(), links_.end(), receiver,
                                [](const Link& l, ElementId r) { return l.receiver.bits < r.bits; });
  auto upper = lower;
  while (upper != links_.end() && upper->receiver == receiver) ++upper;
  return {lower, upper};
}

}  // namespace twopass
