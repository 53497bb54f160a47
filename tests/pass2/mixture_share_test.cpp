// The adaptive BSDF share of the gather mixture (mixture_share.h): concentrated links get a
// low share, broad or poorly sampled ones the BSDF, and the geometric hit probability is
// the projected solid angle it claims to be.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pass2_gather/mixture_share.h"

namespace twopass {
namespace {

float shareOf(const std::vector<LinkSpread>& sources, uint32_t hits) {
  return MixtureShareModel::shareOfLevel(MixtureShareModel::preferredLevel(sources, hits));
}

TEST(MixtureShare, ConcentratedLinksWellSampledLeanOnTheLinks) {
  // One small bright source holding all the light, seen in 2% of the cosine lobe.
  const float share = shareOf({{1.0f, 0.02f}}, 10'000);
  EXPECT_EQ(share, MixtureShareModel::shareOfLevel(128));  // the lowest level, kMinShare
  EXPECT_LT(share, 0.51f);
}

TEST(MixtureShare, BroadLinksTakeTheBsdfOnly) {
  // Ten sources each delivering what cosine sampling already finds there.
  const std::vector<LinkSpread> broad(10, {0.1f, 0.1f});
  EXPECT_EQ(shareOf(broad, 10'000), 1.0f);
}

TEST(MixtureShare, FewParticlesAreNotTrusted) {
  // The same concentrated source seen by two particles only: their light is mostly unknown.
  EXPECT_EQ(shareOf({{1.0f, 0.02f}}, 2), 1.0f);
}

TEST(MixtureShare, LinksAimedAtHiddenPointsAreNotTrusted) {
  // A source in a quarter of the cosine lobe: worth aiming at when link samples see it, not
  // when nine in ten of them find it hidden.
  EXPECT_EQ(shareOf({{1.0f, 0.25f, 1.0f}}, 10'000), MixtureShareModel::shareOfLevel(128));
  EXPECT_EQ(shareOf({{1.0f, 0.25f, 0.1f}}, 10'000), 1.0f);
}

TEST(MixtureShare, ModelledCostMatchesItsFormula) {
  // mu = 0.2 + 0.8 * 64 / (64 + 64) = 0.6; at a = 0.5 (link cost 1.15), a visible share of 0.5:
  // (0.4^2 * 1 / (0.5 * 0.25 + 0.5 * 0.8 * 0.5 * 1) + 0.6^2 / 0.5) * 1.15.
  const std::vector<LinkSpread> one{{1.0f, 0.25f, 0.5f}};
  const float expected = float((0.16 / (0.125 + 0.2) + 0.36 / 0.5) * 1.15);
  EXPECT_NEAR(MixtureShareModel::modelledCost(one, 64, 0.5f), expected, 1e-5f);
  // a = 1: the BSDF alone, no link cost: 0.16 * 1 / 0.25 + 0.36.
  EXPECT_NEAR(MixtureShareModel::modelledCost(one, 64, 1.0f), 0.64f + 0.36f, 1e-5f);
}

TEST(MixtureShare, HitProbabilityIsTheProjectedSolidAngleOfAFacingDisk) {
  // A 0.01 m^2 source 2 m above a receiver, facing it: A / (pi d^2 + A).
  const float p = MixtureShareModel::bsdfHitProbability({0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {0, 0, -1}, 0.01f);
  EXPECT_NEAR(p, 0.01f / (kPi * 4.0f + 0.01f), 1e-7f);
  // At 60 degrees from the receiver's normal, the source parallel to the receiver (so also
  // seen at 60 degrees): cos^2 = 1/4 of the area.
  const Vec3 at(2.0f * std::sin(kPi / 3), 0.0f, 2.0f * std::cos(kPi / 3));
  const float tilted = MixtureShareModel::bsdfHitProbability({0, 0, 0}, {0, 0, 1}, at, {0, 0, -1}, 0.01f);
  EXPECT_NEAR(tilted, 0.01f * 0.25f / (kPi * 4.0f + 0.01f * 0.25f), 1e-6f);
  // A huge source next to the receiver: bounded by 1. A cluster's unknown orientations: 1/2 each.
  EXPECT_LE(MixtureShareModel::bsdfHitProbability({0, 0, 0}, {0, 0, 1}, {0, 0, 0.01f}, {0, 0, -1}, 100.0f), 1.0f);
  EXPECT_NEAR(MixtureShareModel::bsdfHitProbability({0, 0, 0}, {}, {0, 0, 2}, {}, 0.04f),
              0.01f / (kPi * 4.0f + 0.01f), 1e-7f);
}

}  // namespace
}  // namespace twopass
