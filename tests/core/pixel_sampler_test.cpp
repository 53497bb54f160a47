// The per-pixel sampler: a pure function of its keys, and Owen-scrambled Sobol sets that
// keep the (0,2)-net stratification of the first two Sobol dimensions.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "core/pixel_sampler.h"

namespace twopass {
namespace {

TEST(PixelSampler, SecondSobolDimensionMatchesItsRecursiveDefinition) {
  for (uint32_t i = 0; i < 5000; ++i) {
    const uint32_t index = i * 2654435761u;
    uint32_t expected = 0, bits = index;
    for (uint32_t v = 1u << 31; bits != 0; bits >>= 1, v ^= v >> 1)
      if (bits & 1u) expected ^= v;
    ASSERT_EQ(sobol::dimension1(index), expected);
  }
  // The first points of dimension 1: 0, 1/2, 3/4, 1/4 (as 32-bit fractions).
  EXPECT_EQ(sobol::dimension1(0), 0u);
  EXPECT_EQ(sobol::dimension1(1), 0x80000000u);
  EXPECT_EQ(sobol::dimension1(2), 0xc0000000u);
  EXPECT_EQ(sobol::dimension1(3), 0x40000000u);
}

// next2D computes the scrambled Sobol point with the reversals cancelled and dimension 1 from
// byte tables; it must give exactly the values of the plain definition.
TEST(PixelSampler, FastSetsEqualTheirPlainDefinition) {
  for (uint32_t i = 0; i < 5000; ++i) {
    const uint32_t index = i * 2654435761u;
    ASSERT_EQ(sobol::reversedDimension1(index), sobol::reverseBits(sobol::dimension1(index)));
  }
  for (uint64_t seed : {1ull, 42ull})
    for (uint64_t pixel : {0ull, 9999ull})
      for (uint32_t sample : {0u, 1u, 77u, 4096u, 123457u}) {
        PixelSampler sampler(seed, pixel, sample);
        const uint64_t key = hashKeys(seed, pixel, 0x5eedb01ull);
        for (uint64_t set = 1; set <= PixelSampler::kSobolSets; ++set) {
          const uint64_t h = mix64(key ^ (0x9e3779b97f4a7c15ull * set));
          const uint32_t index = sobol::nestedUniformScramble(sample, uint32_t(h));
          const uint64_t scramble = mix64(h);
          const float x = bitsToUnitFloat(sobol::nestedUniformScramble(sobol::dimension0(index), uint32_t(scramble)));
          const float y =
              bitsToUnitFloat(sobol::nestedUniformScramble(sobol::dimension1(index), uint32_t(scramble >> 32)));
          const Vec2 v = sampler.next2D();
          ASSERT_EQ(v.x, x) << "set " << set;
          ASSERT_EQ(v.y, y) << "set " << set;
        }
      }
}

TEST(PixelSampler, ValuesArePureFunctionsOfTheKeys) {
  PixelSampler a(5, 1234, 17), b(5, 1234, 17), other(5, 1234, 18);
  for (int i = 0; i < 40; ++i) {
    const Vec2 va = a.next2D(), vb = b.next2D(), vo = other.next2D();
    ASSERT_EQ(va.x, vb.x);
    ASSERT_EQ(va.y, vb.y);
    ASSERT_TRUE(va.x != vo.x || va.y != vo.y);
    ASSERT_GE(va.x, 0.0f);
    ASSERT_LT(va.x, 1.0f);
  }
}

// Owen scrambling preserves the net property: the first 2^m samples of every 2D set put
// exactly one point in each elementary interval of area 2^-m (here all 2^a x 2^(m-a) grids).
TEST(PixelSampler, EveryTwoDimensionalSetIsAZeroTwoNet) {
  const int m = 6, n = 1 << m;
  for (uint64_t pixel : {0ull, 77ull, 123456ull}) {
    std::vector<std::vector<Vec2>> sets(PixelSampler::kSobolSets);
    for (uint32_t s = 0; s < uint32_t(n); ++s) {
      PixelSampler sampler(3, pixel, s);
      for (uint32_t k = 0; k < PixelSampler::kSobolSets; ++k) sets[k].push_back(sampler.next2D());
    }
    for (uint32_t k = 0; k < PixelSampler::kSobolSets; ++k)
      for (int a = 0; a <= m; ++a) {
        std::set<int> cells;
        const int nx = 1 << a, ny = 1 << (m - a);
        for (const Vec2& v : sets[k]) cells.insert(int(v.x * nx) * ny + int(v.y * ny));
        ASSERT_EQ(int(cells.size()), n) << "pixel " << pixel << " set " << k << " grid " << nx << "x" << ny;
      }
  }
}

TEST(PixelSampler, SetsOfOnePixelAreDecorrelated) {
  // Sets k and k+1 of the same pixel must not be the same point set (padding by shuffling).
  PixelSampler sampler(3, 42, 5);
  const Vec2 first = sampler.next2D(), second = sampler.next2D();
  EXPECT_TRUE(first.x != second.x || first.y != second.y);
  // Correlation of x between two sets over many samples is near zero.
  double sxy = 0, sx = 0, sy = 0;
  const int n = 4096;
  for (uint32_t s = 0; s < uint32_t(n); ++s) {
    PixelSampler p(3, 42, s);
    const float x = p.next2D().x, y = p.next2D().x;
    sxy += x * y;
    sx += x;
    sy += y;
  }
  const double covariance = sxy / n - (sx / n) * (sy / n);
  EXPECT_NEAR(covariance / (1.0 / 12.0), 0.0, 0.06);
}

}  // namespace
}  // namespace twopass
