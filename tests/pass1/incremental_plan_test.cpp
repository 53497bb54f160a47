// The incremental phase's plan (pass1_hmcr/incremental_plan.h): the steps follow from the
// decay, and the scale is the largest whose steps fit the budget.
#include <gtest/gtest.h>

#include <cmath>

#include "pass1_hmcr/incremental_plan.h"

namespace twopass {
namespace {

TEST(IncrementalPlan, StepsToTheStopAreLnTargetOverLnDecay) {
  // From all the emitted power unshot (the first step), with plenty reflected so that the
  // stop on the emitted power binds: the smallest n with decay^n < 0.001.
  for (const double decay : {0.5, 0.8, 0.9, 0.95, 0.99}) {
    const uint32_t n = incrementalStepsLeft(1.0, 1e9, decay, 0.001, 100'000);
    EXPECT_LT(std::pow(decay, n), 0.001) << decay;
    EXPECT_GE(std::pow(decay, n - 1), 0.001) << decay;
    EXPECT_EQ(n, uint32_t(std::ceil(std::log(0.001) / std::log(decay)))) << decay;
  }
  EXPECT_EQ(incrementalStepsLeft(1.0, 0.0, 0.9, 0.001, 100'000), 66u);  // closed: reflected grows to 9
  EXPECT_EQ(incrementalStepsLeft(1.0, 0.0, 0.95, 0.001, 100'000), 135u);
  // The stop on what was reflected: light that mostly died at once (0.5% left after the
  // first step) goes on until it is below 0.1% of all that is reflected, at 0.9 ten times
  // the first bounce's 0.5%: 0.9^n < 0.01, 44 steps.
  EXPECT_EQ(incrementalStepsLeft(0.005, 0.005, 0.9, 0.001, 100'000), 44u);
  EXPECT_EQ(incrementalStepsLeft(1.0, 0.0, 1.0, 0.001, 500), 500u);  // never: the cap
  EXPECT_EQ(incrementalStepsLeft(1.0, 0.0, 0.9, 0.001, 20), 20u);
}

TEST(IncrementalPlan, AFixedEighthOfTheBudgetCannotFinishBrightRooms) {
  // The old split: every step at the scale P / 8. At rho 0.9 the 66 steps cost about
  // P / 8 / (1 - 0.9) = 1.25 P: the budget ran out after 16 steps at any P.
  const uint64_t budget = 1'000'000, scale = budget / 8;
  EXPECT_GT(incrementalParticles(scale, 1.0, 0.9, 66), budget);
  EXPECT_LE(incrementalParticles(scale, 1.0, 0.9, 15), budget);
  EXPECT_GT(incrementalParticles(scale, 1.0, 0.9, 16), budget);
  EXPECT_GT(incrementalParticles(scale * 10, 1.0, 0.9, 16), budget * 10);  // the same at 10x
  // At rho 0.5 the 10 steps took a quarter of it, and still do.
  EXPECT_NEAR(double(incrementalParticles(scale, 1.0, 0.5, 10)), 0.25 * double(budget), 0.01 * double(budget));
  EXPECT_EQ(incrementalScale(scale, 1.0, 0.5, 10, budget / 2), scale);
}

TEST(IncrementalPlan, TheScaleIsTheLargestThatFits) {
  for (const double decay : {0.8, 0.9, 0.95, 0.99}) {
    const uint32_t steps = incrementalStepsLeft(1.0, 0.0, decay, 0.001, 1000);
    for (const uint64_t budget : {200'000ull, 500'000ull, 5'000'000ull}) {
      const uint64_t scale = incrementalScale(125'000, 1.0, decay, steps, budget);
      ASSERT_GE(scale, kMinIncrementalStep);
      ASSERT_LE(scale, 125'000u);
      if (incrementalParticles(kMinIncrementalStep, 1.0, decay, steps) > budget) {
        EXPECT_EQ(scale, kMinIncrementalStep) << decay << " " << budget;  // nothing fits: the smallest
        continue;
      }
      EXPECT_LE(incrementalParticles(scale, 1.0, decay, steps), budget) << decay << " " << budget;
      if (scale < 125'000) {
        EXPECT_GT(incrementalParticles(scale + 1, 1.0, decay, steps), budget) << decay << " " << budget;
      }
    }
  }
}

TEST(IncrementalPlan, StepsShootInProportionToTheirUnshotPower) {
  EXPECT_EQ(incrementalStepParticles(100'000, 1.0), 100'000u);  // the first: all the emission
  EXPECT_EQ(incrementalStepParticles(100'000, 0.3), 30'000u);
  EXPECT_EQ(incrementalStepParticles(100'000, 0.001), 2'000u);  // a fiftieth of the scale
  EXPECT_EQ(incrementalStepParticles(10'000, 0.001), kMinIncrementalStep);
  EXPECT_EQ(incrementalStepParticles(500, 1.0), 500u);  // a first step smaller than the floor
}

TEST(IncrementalPlan, DecayIsThePriorUntilTheReflectedLightIsSeen) {
  EXPECT_DOUBLE_EQ(plannedDecay(0.8, 0, 1.0, 0.0), 0.8);
  EXPECT_DOUBLE_EQ(plannedDecay(0.8, 1, 1.0, 0.01), 0.8);  // the emission mostly died at once
  EXPECT_DOUBLE_EQ(plannedDecay(0.8, 1, 1.0, 0.9), 0.9);
  EXPECT_DOUBLE_EQ(plannedDecay(0.8, 2, 0.01, 0.009), 0.9);  // from then on, what is seen
  EXPECT_DOUBLE_EQ(plannedDecay(0.8, 5, 0.01, 0.02), 0.9999);
}

}  // namespace
}  // namespace twopass
