// Pass 1's memory budget (issue 26, "pass 1 respects a memory budget").
//
// Pass 1 counts what it allocates itself, element by element, link by link and particle
// record by record (the scene, its textures and the Embree BVH are the loader's, already
// resident when pass 1 starts, and not counted). The limit is split in three shares:
//   - elements (the hierarchy and the solver's per-element arrays): half of the limit; at
//     it no element is split any more, deposits stay at the leaf they reach;
//   - links, counted with the merge's transient copies: a quarter; over it, the per-receiver
//     cap of the next merges is lowered (down to one link per receiver);
//   - one iteration's particle records and link deposits: a quarter; an iteration shoots at
//     most the particles that fit (more, shorter iterations; the budget is unchanged).
// A solution made under the limit is an ordinary solution (coarser, fewer links).
#pragma once

#include <cstdint>
#include <string>

#include "pass1_solution/pass1_solution.h"

namespace twopass {

// Bytes the machine gives this process: the smaller of physical memory and the cgroup limit
// (v2 memory.max, v1 memory.limit_in_bytes), 0 when neither can be read.
uint64_t machineMemoryBytes();
// The default limit: half of machineMemoryBytes() (the scene, the BVH and pass 2 need the
// rest), 4 GiB when the machine cannot be read.
uint64_t defaultPass1MemoryLimit();

// Bytes per unit of what pass 1 allocates (sizes of the structures plus the solver's arrays).
struct Pass1MemoryCosts {
  static uint64_t perElement();   // SurfaceElement + radiosity, irradiance, unshot, ... mix sums
  static uint64_t perLink();      // a Link, three times: old array, merged ranges, new array
  static uint64_t perParticle();  // a ParticleRecord, its deposits and their sort keys
};

class MemoryBudget {
 public:
  explicit MemoryBudget(uint64_t limitBytes) : limit_(limitBytes) {}
  uint64_t limit() const { return limit_; }
  // Whether `elements` elements (after a split) fit in their share.
  bool elementsFit(uint64_t elements) const { return elements * Pass1MemoryCosts::perElement() <= limit_ / 2; }
  // The largest particle count of one iteration that fits in its share (at least 1,000).
  uint64_t particlesThatFit() const;
  // The per-receiver cap for the next merge, given the links the last one left and the cap
  // asked for: lowered in proportion once links exceed their share.
  uint32_t linkCap(uint64_t links, uint32_t asked) const;
  uint64_t linkShare() const { return limit_ / 4; }
  // After an iteration's merge: what pass 1 holds (its peak) into stats.memoryPeak, and into
  // stats.memoryWanted the smallest limit under which nothing would have been refused (each
  // share scaled up to what was asked of it: the leaves kept from splitting split, the links
  // at the asked cap, the iteration's asked particles).
  void note(Pass1Statistics& stats, uint64_t elements, uint64_t links, uint32_t askedLinkCap, uint32_t linkCap,
            uint64_t particlesAsked, uint64_t particles) const;

 private:
  uint64_t limit_;
};

}  // namespace twopass
