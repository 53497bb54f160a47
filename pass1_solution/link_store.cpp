#include "pass1_solution/link_store.h"

#include <algorithm>

namespace twopass {
namespace {

uint64_t linkKey(ElementId receiver, ElementId source) { return (uint64_t(receiver.bits) << 32) | source.bits; }

bool linkLess(const Link& a, const Link& b) {
  const uint64_t ka = linkKey(a.receiver, a.source), kb = linkKey(b.receiver, b.source);
  return ka != kb ? ka < kb : a.flags < b.flags;
}

}  // namespace

void LinkStore::merge(std::vector<LinkDeposit>& deposits, float keepWeight, float newWeight, uint32_t maxPerReceiver,
                      const std::function<ElementId(ElementId)>& parentOf) {
  // Stable: deposits of one link are summed in their given (particle) order.
  std::stable_sort(deposits.begin(), deposits.end(), [](const LinkDeposit& a, const LinkDeposit& b) {
    const uint64_t ka = linkKey(a.receiver, a.source), kb = linkKey(b.receiver, b.source);
    return ka != kb ? ka < kb : a.flags < b.flags;
  });
  std::vector<Link> fresh;
  for (const LinkDeposit& d : deposits) {
    if (!fresh.empty() && fresh.back().receiver == d.receiver && fresh.back().source == d.source &&
        fresh.back().flags == d.flags) {
      fresh.back().power += d.power;
      ++fresh.back().hits;
    } else {
      fresh.push_back(Link{d.receiver, d.source, d.power, 1, d.flags});
    }
  }
  for (Link& l : fresh) l.power *= newWeight;

  std::vector<Link> merged;
  merged.reserve(links_.size() + fresh.size());
  size_t i = 0, j = 0;
  while (i < links_.size() || j < fresh.size()) {
    if (j == fresh.size() || (i < links_.size() && linkLess(links_[i], fresh[j]))) {
      merged.push_back(links_[i++]);
      merged.back().power *= keepWeight;
    } else if (i == links_.size() || linkLess(fresh[j], links_[i])) {
      merged.push_back(fresh[j++]);
    } else {
      Link l = links_[i++];
      l.power = l.power * keepWeight + fresh[j].power;
      l.hits += fresh[j++].hits;
      merged.push_back(l);
    }
  }
  // Enforce the cap receiver by receiver.
  links_.clear();
  std::vector<Link> group;
  for (size_t start = 0; start < merged.size();) {
    size_t end = start;
    while (end < merged.size() && merged[end].receiver == merged[start].receiver) ++end;
    if (end - start > maxPerReceiver) {
      group.assign(merged.begin() + long(start), merged.begin() + long(end));
      enforceCap(group, maxPerReceiver, parentOf);
      links_.insert(links_.end(), group.begin(), group.end());
    } else {
      links_.insert(links_.end(), merged.begin() + long(start), merged.begin() + long(end));
    }
    start = end;
  }
}

void LinkStore::enforceCap(std::vector<Link>& group, uint32_t maxPerReceiver,
                           const std::function<ElementId(ElementId)>& parentOf) {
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
    ++mergedIntoParents_;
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
}

std::span<const Link> LinkStore::arrivingAt(ElementId receiver) const {
  auto lower = std::lower_bound(links_.begin(), links_.end(), receiver,
                                [](const Link& l, ElementId r) { return l.receiver.bits < r.bits; });
  auto upper = lower;
  while (upper != links_.end() && upper->receiver == receiver) ++upper;
  return {lower, upper};
}

}  // namespace twopass
