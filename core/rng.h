// Counter-based random numbers: every value is a pure function of its keys, so results
// never depend on which thread computed what. Keys: (seed, pixel, sample) for camera
// paths, (seed, iteration, particle) for pass-1 particles.
#pragma once

#include <cstdint>

#include "core/math.h"

namespace twopass {

// SplitMix64 finalizer: a strong 64-bit mixing function.
constexpr uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

constexpr uint64_t hashKeys(uint64_t a, uint64_t b, uint64_t c = 0) {
  return mix64(mix64(mix64(a) ^ b) ^ c);
}

// Maps 32 random bits to [0, 1): 24 bits so the result is exactly representable and < 1.
constexpr float bitsToUnitFloat(uint32_t bits) { return float(bits >> 8) * 0x1p-24f; }

// A stream of independent uniform numbers addressed by (key, dimension).
class RandomStream {
 public:
  constexpr RandomStream(uint64_t seed, uint64_t key1, uint64_t key2) : base_(hashKeys(seed, key1, key2)) {}
  constexpr uint64_t nextBits() { return mix64(base_ + 0xd1b54a32d192ed03ull * ++dimension_); }
  constexpr float next1D() { return bitsToUnitFloat(uint32_t(nextBits() >> 32)); }
  constexpr Vec2 next2D() {
    const uint64_t b = nextBits();
    return {bitsToUnitFloat(uint32_t(b >> 32)), bitsToUnitFloat(uint32_t(b))};
  }
  constexpr uint32_t dimension() const { return uint32_t(dimension_); }

 private:
  uint64_t base_;
  uint64_t dimension_ = 0;
};

}  // namespace twopass
