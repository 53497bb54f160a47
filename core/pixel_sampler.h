// Per-pixel sample values: a pure function of (seed, pixel index, sample index, dimension),
// so images do not depend on thread count or tile order.
//
// The first kSobolSets requests use the 2D Sobol (0,2)-sequence with hash-based Owen
// scrambling (Burley 2020, "Practical Hash-based Owen Scrambling"): each request is its own
// independently shuffled and scrambled 2D set ("padding"), which keeps the excellent 2D
// stratification of camera film, light and BSDF samples of the first bounces while
// decorrelating the sets. Later requests fall back to core/rng.h RandomStream.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "core/rng.h"

namespace twopass {

namespace sobol {

constexpr uint32_t reverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// First Sobol dimension: the van der Corput sequence in base 2.
constexpr uint32_t dimension0(uint32_t index) { return reverseBits(index); }

// Second Sobol dimension: direction numbers v_k = v_{k-1} ^ (v_{k-1} >> 1), v_0 = 2^31.
struct Dimension1Directions {
  uint32_t v[32] = {};
  constexpr Dimension1Directions() {
    v[0] = 1u << 31;
    for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
  }
};
inline constexpr Dimension1Directions kDimension1{};

// Branch-free (the compiler vectorizes it): scrambled indices have all 32 bits random, so a
// loop with a branch per bit would mispredict constantly.
constexpr uint32_t dimension1(uint32_t index) {
  uint32_t result = 0;
  for (int k = 0; k < 32; ++k) result ^= kDimension1.v[k] & (0u - ((index >> k) & 1u));
  return result;
}

// reverseBits(dimension1(index)) from four byte tables: dimension 1 is linear over GF(2) in
// the bits of the index, and so is the bit reversal, so each byte of the index contributes
// the XOR of its bits' reversed direction numbers. The scramble below works on reversed
// values, so next2D needs the reversed point, and the tables spare it the 32-step loop and
// one reversal.
struct ReversedDimension1Tables {
  uint32_t byte[4][256] = {};
  constexpr ReversedDimension1Tables() {
    for (int b = 0; b < 4; ++b)
      for (uint32_t value = 0; value < 256; ++value)
        for (int bit = 0; bit < 8; ++bit)
          if (value >> bit & 1u) byte[b][value] ^= reverseBits(kDimension1.v[8 * b + bit]);
  }
};
inline constexpr ReversedDimension1Tables kReversedDimension1{};

constexpr uint32_t reversedDimension1(uint32_t index) {
  return kReversedDimension1.byte[0][index & 0xffu] ^ kReversedDimension1.byte[1][index >> 8 & 0xffu] ^
         kReversedDimension1.byte[2][index >> 16 & 0xffu] ^ kReversedDimension1.byte[3][index >> 24];
}

// Laine-Karras style hash whose bit j depends only on bits <= j of x (constants from
// Burley 2020). Applied to bit-reversed values it is a nested uniform (Owen) scramble.
constexpr uint32_t laineKarrasPermutation(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

constexpr uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarrasPermutation(reverseBits(x), seed));
}

}  // namespace sobol

class PixelSampler {
 public:
  static constexpr uint32_t kSobolSets = 16;

  constexpr PixelSampler(uint64_t seed, uint64_t pixel, uint32_t sample)
      : pixelKey_(hashKeys(seed, pixel, 0x5eedb01ull)),
        reversedSample_(sobol::reverseBits(sample)),
        fallback_(seed, pixel, sample) {}

  // The shuffled index is nestedUniformScramble(sample), the point nestedUniformScramble of
  // (dimension0(index), dimension1(index)); written out, the reversals around the scramble
  // cancel against dimension 0's and the reversed dimension-1 tables (3 reversals, not 7).
  Vec2 next2D() {
    if (set_ >= kSobolSets) return fallback_.next2D();
    const uint64_t h = mix64(pixelKey_ ^ (0x9e3779b97f4a7c15ull * ++set_));
    const uint32_t index = sobol::reverseBits(sobol::laineKarrasPermutation(reversedSample_, uint32_t(h)));
    const uint64_t scramble = mix64(h);
    const uint32_t x = sobol::reverseBits(sobol::laineKarrasPermutation(index, uint32_t(scramble)));
    const uint32_t y =
        sobol::reverseBits(sobol::laineKarrasPermutation(sobol::reversedDimension1(index), uint32_t(scramble >> 32)));
    return {bitsToUnitFloat(x), bitsToUnitFloat(y)};
  }
  // A 1D value uses the first coordinate of its own set (Owen-scrambled van der Corput).
  float next1D() { return set_ >= kSobolSets ? fallback_.next1D() : next2D().x; }
  // A value that needs no stratification (Russian roulette): does not use up a Sobol set.
  float nextUnstratified1D() { return fallback_.next1D(); }

 private:
  uint64_t pixelKey_;
  uint32_t reversedSample_;
  uint32_t set_ = 0;
  RandomStream fallback_;
};

}  // namespace twopass
