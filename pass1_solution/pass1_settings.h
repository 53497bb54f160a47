// Options of pass 1, the hierarchical Monte Carlo radiosity (METHOD.md section 1).
#pragma once

#include <cstdint>

namespace twopass {

struct Pass1Settings {
  // Stopping: whichever binds first. 0 disables a criterion (at least one must be set;
  // with none, the particle budget defaults to 1,000,000).
  uint64_t particles = 1'000'000;  // total particle budget over all iterations
  double timeBudgetSeconds = 0;    // wall-clock budget
  // With a time budget: the incremental phase may go on past it, up to this wall-clock time
  // from the start, so that a short budget still distributes the light instead of leaving
  // most of it unshot (a first pass and a final image far too dark). 0: no extension.
  double incrementalTimeBudgetSeconds = 0;
  // Regular (Jacobi) phase: stop when the estimated relative error falls below this. The
  // estimate (Pass1Statistics::relativeStandardError) is the area-weighted mean deviation of
  // each leaf's new iteration estimate from its running average, over the average, scaled by
  // sqrt(new / total particles): an error per element, not of the mean radiosity. It is
  // optimistic (correlated Jacobi iterations, errors frozen in earlier): a relative knob.
  // Measured: bench/SPEED_ACCURACY.md, "Pass1Settings::convergence".
  double convergence = 0;

  // Refinement oracle, on (source, receiver) pairs as in hierarchical radiosity: from the
  // top clusters, refine the larger of the two (the receiver towards the hit, the source
  // towards the shooting leaf) until A_rcv * F_est * pi * rho_rcv * B_src < eps * Phi_max,
  // F_est = A_src / (pi d^2 + A_src) times clamped cosines, B_src the source element's
  // (average) shot radiosity, Phi_max the total emitted power (luminance); also stop at the
  // minimum area. The receiver level is where the deposit goes, the source level is the
  // link's source. Finer (1e-4) pays only in long renders: few particles, fine elements.
  // Measured: bench/SPEED_ACCURACY.md, "Pass1Settings::eps".
  float eps = 5e-4f;
  float minAreaFraction = 1e-6f;  // of the total diffuse surface area
  uint64_t seed = 1;

  // Particles per regular iteration. 0: particles / 8, at least 10,000; without a particle
  // budget, timedParticlesPerIteration (at least 1,000), and at least the patch count where
  // timedIterationsCoverPatches (one particle per patch and iteration). Incremental steps
  // shoot in proportion to their unshot power (at least 1,000 and a fiftieth of their
  // scale), at most this many for all the emitted power; with a particle budget, fewer where
  // the steps the albedo needs to reach incrementalUnshotFraction would not fit in
  // incrementalParticleShare of it (pass1_hmcr/incremental_plan.h).
  uint64_t particlesPerIteration = 0;
  // At most this share of a particle budget for the incremental phase (all of it only when its
  // smallest steps do not fit): the rest, two regular steps of the default size, averages
  // noise. Per particle both phases are worth about the same, but the incremental phase's
  // later, weak steps deposit coarsely while regular steps (bright sources) deposit finely:
  // at 0.5 the closed furnace of tests/pass1/radiosity_test.cpp (rho 0.9, eps 5e-3, 3M)
  // had its corner leaves 34-36% high over six seeds, at 0.75 27-29% as before this plan.
  double incrementalParticleShare = 0.75;
  uint64_t timedParticlesPerIteration = 200'000;
  bool timedIterationsCoverPatches = true;
  // Incremental (progressive) steps until the unshot power is below this fraction of the
  // emitted power and of all the power diffuse surfaces have reflected so far, then regular
  // steps averaged by their sample weights. The second bound matters where most of the
  // emitted power dies at once (scenes/stress/mirror-room). 0.1%, not the literature's 1%:
  // light left unshot stays missing from the regular average, and at 1% `final` was dark.
  // Measured: bench/SPEED_ACCURACY.md, "Pass1Settings::incrementalUnshotFraction".
  double incrementalUnshotFraction = 0.001;
  // All iterations, incremental ones included: enough for the incremental phase up to
  // albedo 0.99 (ln(0.001) / ln(0.99) = 687 steps; 0.95: 135, 0.9: 66).
  uint32_t maxIterations = 1000;

  int maxSpecularDepth = 16;  // mirror / glass bounces a particle may take
  bool useClusters = true;    // clusters above the patches (receive and shoot through them)
  // Link memory bound: per receiver element, at most this many links; the weakest are
  // merged into their source's parent until the cap holds.
  uint32_t maxLinksPerElement = 24;
  // What pass 1 may allocate itself (pass1_hmcr/memory_budget.h), bytes; 0: the default,
  // half of the machine's memory (or of the cgroup limit). Near it pass 1 stops refining,
  // caps links lower and shoots fewer particles per iteration. The solution file keeps the
  // limit used.
  uint64_t memoryLimitBytes = 0;
};

}  // namespace twopass
