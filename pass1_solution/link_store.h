// Links of pass 1: at every receiving element, the power delivered per source element
// (and per path kind), kept sorted by (receiver, source, flags) in one compact array.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/math.h"
#include "pass1_solution/element_hierarchy.h"

namespace twopass {

enum LinkFlags : uint8_t {
  // The particle went through mirror or glass on the way; the link's source is then the
  // root element of the last mirror / glass patch it left (the apparent source).
  kLinkSpecular = 1,
  kLinkMedium = 2,    // the particle crossed a participating medium, or the receiver is a volume element
  // With kLinkSpecular: the emitted share of the light, along a chain of mirror and glass
  // vertices that only gather rays can find (SpecularChain::gatherOnly). Pass 2's final
  // gather may take this light from the link instead of from its rays.
  kLinkCaustic = 4,
};

struct Link {
  ElementId receiver;
  ElementId source;
  Rgb power{0.0f};  // estimate of the total power this source delivers to the receiver, W
  uint32_t hits = 0;
  uint8_t flags = 0;
};

// One particle's deposit as the link bookkeeping sees it.
struct LinkDeposit {
  ElementId receiver;
  ElementId source;
  Rgb power;
  uint8_t flags;
};

class LinkStore {
 public:
  // Merges one iteration's deposits. Existing powers are scaled by keepWeight and the new
  // deposits by newWeight (incremental steps: 1 and 1; regular steps: the running average
  // W / (W + N) and N / (W + N)). Deposits must be in a deterministic order; the result
  // does not depend on how they were produced, nor on the thread count (receivers are merged
  // and capped in parallel, each on its own).
  // `parentOf` lifts a source to its parent (invalid ElementId when it has none); used to
  // keep at most maxPerReceiver links at each receiver by merging the weakest upwards.
  void merge(std::vector<LinkDeposit>& deposits, float keepWeight, float newWeight, uint32_t maxPerReceiver,
             const std::function<ElementId(ElementId)>& parentOf);

  // Links arriving at one receiver (sorted by source).
  std::span<const Link> arrivingAt(ElementId receiver) const;
  const std::vector<Link>& all() const { return links_; }
  std::vector<Link>& mutableAll() { return links_; }
  size_t size() const { return links_.size(); }
  size_t bytesUsed() const { return links_.capacity() * sizeof(Link); }
  uint64_t mergedIntoParents() const { return mergedIntoParents_; }

 private:
  // Returns how many links it lifted. Static: called for many receivers at once.
  static uint64_t enforceCap(std::vector<Link>& group, uint32_t maxPerReceiver,
                             const std::function<ElementId(ElementId)>& parentOf);

  std::vector<Link> links_;
  uint64_t mergedIntoParents_ = 0;
};

}  // namespace twopass
