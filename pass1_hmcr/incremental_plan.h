// How many particles each incremental (progressive) step of pass 1 shoots, planned from the
// albedo so the phase reaches its stop (Pass1Settings::incrementalUnshotFraction) within the
// particle budget.
//
// Each step shoots the unshot power, which the next step finds multiplied by about the mean
// albedo the light meets (the decay): relative error eps needs about ln(eps) / ln(decay) steps
// (10 at 0.5, 66 at 0.9, 135 at 0.95 for 0.1%). A step of unshot fraction u shoots scale x u
// particles (at least a floor), so every particle carries the same power (the split of a fixed
// number of particles over steps of power U_k with the least variance, sum U_k^2 / N_k, is
// N_k proportional to U_k). The steps then cost about scale / (1 - decay) in all: with a
// fixed scale (the particle budget's eighth) a budget ran out after a fixed number of steps
// whatever its size (rho 0.9: 16 steps, 18.5% unshot at 1M, 10M or 20M particles). Here the
// scale is the largest that lets the steps predicted to the stop fit the phase's share of the
// budget, re-planned before every step from the decay measured so far.
#pragma once

#include <cstdint>

#include "pass1_solution/pass1_settings.h"
#include "pass1_solution/pass1_solution.h"

namespace twopass {

// No incremental step shoots fewer particles than this (nor fewer than its scale / 50).
constexpr uint64_t kMinIncrementalStep = 1000;

// The particles of a step of unshot fraction u (of the emitted power) at `scale`.
uint64_t incrementalStepParticles(uint64_t scale, double unshotFraction);

// Steps still needed, the next one included, from unshot fraction u and reflected fraction r
// (of the emitted power: all that diffuse surfaces reflected so far) when each step multiplies
// the unshot power by `decay`, until the phase's stop holds: u < target and u < target x r
// (pass1_solver.cpp). At most `cap` (also when decay >= 1).
uint32_t incrementalStepsLeft(double unshotFraction, double reflectedFraction, double decay, double target,
                              uint32_t cap);

// The particles of `steps` steps from unshot fraction u at `scale`.
uint64_t incrementalParticles(uint64_t scale, double unshotFraction, double decay, uint32_t steps);

// The largest scale in [kMinIncrementalStep, maxScale] whose steps fit `budget` particles;
// kMinIncrementalStep when none does (maxScale when it is smaller).
uint64_t incrementalScale(uint64_t maxScale, double unshotFraction, double decay, uint32_t steps, uint64_t budget);

// The decay before the first step has been seen: the area-weighted mean albedo (luminance)
// of the diffuse patches, exact in a closed room of one albedo and an overestimate where light
// escapes (which only makes the first steps smaller).
double priorDecay(const ElementHierarchy& hierarchy);

// The decay to plan with, from the prior and the unshot fractions before and after the last
// step (`steps` steps taken). After the first step the emission's own fate (light escaping
// at once, a black tube) may differ from the reflected light's: the larger of it and the
// prior. From the second on, the last step's ratio. Clamped to [0, 0.9999].
double plannedDecay(double prior, uint32_t steps, double unshotBefore, double unshotAfter);

// The plan as the solver keeps it over the incremental phase. Fractions are of the emitted
// power; everything it reads is summed in a fixed order, so the counts are the same for any
// thread count.
class IncrementalPlanner {
 public:
  // perIteration: the regular steps' size, the largest scale.
  IncrementalPlanner(const ElementHierarchy& hierarchy, const Pass1Settings& used, uint64_t perIteration);
  // The particles of incremental step `iteration` (from 0), `used` particles shot so far.
  // With a particle budget the phase may take Pass1Settings::incrementalParticleShare of it,
  // or all that is left when even the smallest steps to the stop do not fit in that share or
  // when they reach Pass1Settings::maxIterations (no regular step could use the rest).
  uint64_t nextStep(uint32_t iteration, uint64_t used, double unshotFraction, double reflectedFraction);
  // After incremental step number `steps` (from 1) took the unshot fraction from `before` to `after`.
  void observe(uint32_t steps, double before, double after) { decay_ = plannedDecay(prior_, steps, before, after); }
  // Pass1Statistics::unshotDecay and what finishing the phase would take from here.
  void report(Pass1Statistics& stats, double unshotFraction, double reflectedFraction) const;
  double decay() const { return decay_; }

 private:
  const Pass1Settings& settings_;
  double prior_, decay_;
  uint64_t maxScale_, scale_;
};

}  // namespace twopass
