// Equiangular sampling (media/equiangular.h): a density over the segment that integrates to
// one, proportional to 1 / r^2, and samples that follow it.
#include "media/equiangular.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace twopass {
namespace {

TEST(Equiangular, TheDensityIsNormalizedAndFallsOffAsOneOverRSquared) {
  const Vec3 origin{-2, 0.3f, 0}, direction{1, 0, 0}, light{0.5f, 0, 0};
  for (const auto& [begin, end] : {std::pair{0.0f, 5.0f}, std::pair{3.0f, 4.0f}, std::pair{0.0f, 1.0f}}) {
    const EquiangularFrame frame(origin, direction, light, begin, end);
    const int steps = 200000;
    double integral = 0;
    for (int i = 0; i < steps; ++i) integral += frame.density(begin + (end - begin) * (i + 0.5f) / steps);
    EXPECT_NEAR(integral * (end - begin) / steps, 1.0, 1e-4) << begin << " " << end;
    // Proportional to 1 / r^2: at the closest point (h = 0.3) and 1 m further along.
    if (begin == 0.0f && end == 5.0f) {
      EXPECT_NEAR(frame.density(2.5f) / frame.density(3.5f), (0.09 + 1.0) / 0.09, 1e-3);
    }
  }
}

TEST(Equiangular, SamplesFollowTheDensity) {
  const EquiangularFrame frame({0, 0, 0}, {0, 0, 1}, {0.1f, 0, 1.0f}, 0.0f, 3.0f);
  constexpr int kSamples = 100000, kBins = 30;
  int counts[kBins] = {};
  for (int i = 0; i < kSamples; ++i) {
    float pdf = 0;
    const float t = frame.sample((i + 0.5f) / kSamples, &pdf);
    ASSERT_GE(t, -1e-5f);
    ASSERT_LE(t, 3.0f + 1e-5f);
    EXPECT_NEAR(pdf, frame.density(t), 1e-5f * pdf);
    ++counts[std::min(kBins - 1, int(t / 3.0f * kBins))];
  }
  for (int b = 0; b < kBins; ++b) {
    double expected = 0;  // the density's integral over the bin, by the midpoint rule
    for (int k = 0; k < 1000; ++k) expected += frame.density(3.0f * (b + (k + 0.5f) / 1000) / kBins) * 3.0 / kBins / 1000;
    EXPECT_NEAR(counts[b] / double(kSamples), expected, 2e-3 + 0.01 * expected) << b;
  }
}

}  // namespace
}  // namespace twopass
