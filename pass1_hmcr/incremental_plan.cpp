#include "pass1_hmcr/incremental_plan.h"

#include <algorithm>

#include "pass1_solution/element_hierarchy.h"

namespace twopass {

uint64_t incrementalStepParticles(uint64_t scale, double unshotFraction) {
  if (unshotFraction >= 1.0) return scale;  // the first step: all the emitted power
  const uint64_t floor = std::max<uint64_t>(scale / 50, kMinIncrementalStep);
  return std::max<uint64_t>(floor, uint64_t(double(scale) * unshotFraction));
}

uint32_t incrementalStepsLeft(double unshotFraction, double reflectedFraction, double decay, double target,
                              uint32_t cap) {
  if (!(decay < 1.0)) return cap;
  double u = unshotFraction, r = reflectedFraction;
  for (uint32_t n = 1; n <= cap; ++n) {
    u *= decay;
    r += u;
    if (u <= 0 || (u < target && u < target * r)) return n;
  }
  return cap;
}

uint64_t incrementalParticles(uint64_t scale, double unshotFraction, double decay, uint32_t steps) {
  uint64_t total = 0;
  double u = unshotFraction;
  for (uint32_t j = 0; j < steps; ++j, u *= decay) total += incrementalStepParticles(scale, u);
  return total;
}

uint64_t incrementalScale(uint64_t maxScale, double unshotFraction, double decay, uint32_t steps, uint64_t budget) {
  if (maxScale <= kMinIncrementalStep) return maxScale;
  auto fits = [&](uint64_t scale) { return incrementalParticles(scale, unshotFraction, decay, steps) <= budget; };
  if (fits(maxScale)) return maxScale;
  if (!fits(kMinIncrementalStep)) return kMinIncrementalStep;
  uint64_t low = kMinIncrementalStep, high = maxScale;  // fits(low), !fits(high)
  while (high - low > 1) {
    const uint64_t middle = low + (high - low) / 2;
    (fits(middle) ? low : high) = middle;
  }
  return low;
}

double priorDecay(const ElementHierarchy& hierarchy) {
  double weighted = 0, area = 0;
  for (const Patch& p : hierarchy.patches())
    if (p.diffuse) {
      weighted += double(p.area) * luminance(p.albedo);
      area += p.area;
    }
  return area > 0 ? std::clamp(weighted / area, 0.0, 0.9999) : 0.0;
}

double plannedDecay(double prior, uint32_t steps, double unshotBefore, double unshotAfter) {
  const double ratio = unshotBefore > 0 ? unshotAfter / unshotBefore : 0.0;
  const double decay = steps == 0 ? prior : steps == 1 ? std::max(prior, ratio) : ratio;
  return std::clamp(decay, 0.0, 0.9999);
}

IncrementalPlanner::IncrementalPlanner(const ElementHierarchy& hierarchy, const Pass1Settings& used,
                                       uint64_t perIteration)
    : settings_(used), prior_(priorDecay(hierarchy)), decay_(prior_), maxScale_(perIteration), scale_(perIteration) {}

uint64_t IncrementalPlanner::nextStep(uint32_t iteration, uint64_t used, double unshotFraction,
                                      double reflectedFraction) {
  const Pass1Settings& s = settings_;
  if (s.particles > 0) {
    const uint32_t cap = s.maxIterations > iteration ? s.maxIterations - iteration : 1;
    const uint32_t steps =
        incrementalStepsLeft(unshotFraction, reflectedFraction, decay_, s.incrementalUnshotFraction, cap);
    const uint64_t left = s.particles > used ? s.particles - used : 0;
    const uint64_t share = std::min(s.particles, uint64_t(s.incrementalParticleShare * double(s.particles)));
    uint64_t budget = share > used ? share - used : 0;
    // All that is left when no regular step could follow (the iteration limit) or when even
    // the smallest steps do not fit in the share.
    if (steps >= cap || incrementalParticles(kMinIncrementalStep, unshotFraction, decay_, steps) > budget)
      budget = left;
    scale_ = incrementalScale(maxScale_, unshotFraction, decay_, steps, budget);
  }
  return incrementalStepParticles(scale_, unshotFraction);
}

void IncrementalPlanner::report(Pass1Statistics& stats, double unshotFraction, double reflectedFraction) const {
  stats.unshotDecay = decay_;
  constexpr uint32_t kCap = 1'000'000;
  const uint32_t steps =
      incrementalStepsLeft(unshotFraction, reflectedFraction, decay_, settings_.incrementalUnshotFraction, kCap);
  stats.incrementalIterationsLeft = steps;
  stats.incrementalParticlesLeft = incrementalParticles(scale_, unshotFraction, decay_, steps);
  // The smallest budget that finishes from the start: the smallest steps, all of it theirs.
  stats.incrementalMinimumParticles =
      incrementalParticles(kMinIncrementalStep, 1.0, decay_, stats.incrementalIterations + steps);
}

}  // namespace twopass
