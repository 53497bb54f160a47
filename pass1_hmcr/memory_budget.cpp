#include "pass1_hmcr/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>

#include "pass1_hmcr/active_sets.h"
#include "pass1_hmcr/particle_tracer.h"
#include "pass1_solution/link_store.h"

namespace twopass {
namespace {

// A cgroup limit file's number; 0 when absent, "max" or unreadable.
uint64_t readLimit(const char* path) {
  std::ifstream in(path);
  uint64_t value = 0;
  if (!(in >> value)) return 0;
  return value;
}

}  // namespace

uint64_t machineMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGESIZE);
  uint64_t bytes = pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : 0;
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const uint64_t limit = readLimit(path);  // v1 says "no limit" with a number near 2^63
    if (limit > 0 && (bytes == 0 || limit < bytes)) bytes = limit;
  }
  return bytes;
}

uint64_t defaultPass1MemoryLimit() {
  const uint64_t machine = machineMemoryBytes();
  return machine > 0 ? machine / 2 : uint64_t(4) << 30;
}

uint64_t Pass1MemoryCosts::perElement() {
  // The element, the solution's radiosity and irradiance, the solver's unshot, anchor,
  // received power, hits and three marks, the deposit mix's counts and sums, the sampling tables.
  return sizeof(SurfaceElement) + 3 * sizeof(Rgb) + sizeof(Vec2) + sizeof(Rgb64) + 4 + 3 + (8 + 2 * sizeof(Rgb64)) +
         16;
}

uint64_t Pass1MemoryCosts::perLink() { return 3 * sizeof(Link); }

uint64_t Pass1MemoryCosts::perParticle() {
  // Its record, up to two deposits with their sort keys, the fresh links made from them
  // (twice: ranges, then concatenated) and its pending entry in the deposit mix.
  return sizeof(ParticleRecord) + 2 * (sizeof(LinkDeposit) + 16) + 2 * sizeof(Link) + 20;
}

uint64_t MemoryBudget::particlesThatFit() const {
  return std::max<uint64_t>(1000, limit_ / 4 / Pass1MemoryCosts::perParticle());
}

uint32_t MemoryBudget::linkCap(uint64_t links, uint32_t asked) const {
  const uint64_t bytes = links * Pass1MemoryCosts::perLink();
  if (bytes <= linkShare() || asked <= 1) return asked;
  return uint32_t(std::max<uint64_t>(1, uint64_t(double(asked) * double(linkShare()) / double(bytes))));
}

void MemoryBudget::note(Pass1Statistics& stats, uint64_t elements, uint64_t links, uint32_t askedLinkCap,
                        uint32_t linkCap, uint64_t particlesAsked, uint64_t particles) const {
  const uint64_t held = elements * Pass1MemoryCosts::perElement() + links * Pass1MemoryCosts::perLink() +
                        particles * Pass1MemoryCosts::perParticle();
  stats.memoryPeak = std::max(stats.memoryPeak, held);
  const uint64_t elementsAsked = elements + 4 * stats.splitsRefused;
  const uint64_t linksAsked = links * askedLinkCap / std::max(1u, linkCap);
  stats.memoryWanted = std::max({stats.memoryWanted, 2 * elementsAsked * Pass1MemoryCosts::perElement(),
                                 4 * linksAsked * Pass1MemoryCosts::perLink(),
                                 4 * particlesAsked * Pass1MemoryCosts::perParticle()});
}

}  // namespace twopass
