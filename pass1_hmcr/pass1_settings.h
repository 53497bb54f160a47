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
  // optimistic: successive Jacobi iterations shoot from the previous estimate, so their
  // errors are correlated and errors frozen in earlier (incremental phase, refinement) do
  // not average out. Measured on the furnace (rho 0.5) against the true leaf error: 0.0129
  // against 0.0305 at 400k particles, 0.0063 against 0.030 at 1.6M (tests/pass1/
  // stopping_test.cpp). Use it as a relative knob (0.04: 81k particles there, 0.01: 661k).
  double convergence = 0;

  // Refinement oracle, on (source, receiver) pairs as in hierarchical radiosity: from the
  // top clusters, refine the larger of the two (the receiver towards the hit, the source
  // towards the shooting leaf) until A_rcv * F_est * pi * rho_rcv * B_src < eps * Phi_max,
  // F_est = A_src / (pi d^2 + A_src) times clamped cosines, B_src the source element's
  // (average) shot radiosity, Phi_max the total emitted power (luminance); also stop at the
  // minimum area. The receiver level is where the deposit goes, the source level is the
  // link's source.
  // Finer pays only in long renders (22 Dec, bench/SPEED_ACCURACY.md, "Pass 1's resolution"):
  // kitchen, `final --time 1 / 4 / 16`, mean relative MSE of three seeds, 5e-4: 0.00493 /
  // 0.00109 / 0.000541, 1e-4: 0.00640 / 0.00109 / 0.000485 (few particles, fine elements:
  // noisier values at short budgets).
  float eps = 5e-4f;
  float minAreaFraction = 1e-6f;  // of the total diffuse surface area
  uint64_t seed = 1;

  // Particles per regular iteration (incremental steps take a share proportional to
  // their unshot power, at least a fiftieth of this). 0: particles / 8, at least 10,000;
  // without a particle budget, timedParticlesPerIteration (at least 1,000), and at least the
  // patch count where timedIterationsCoverPatches (one particle per patch and iteration).
  uint64_t particlesPerIteration = 0;
  uint64_t timedParticlesPerIteration = 200'000;
  bool timedIterationsCoverPatches = true;
  // Incremental (progressive) steps until the unshot power is below this fraction of the
  // emitted power and of all the power diffuse surfaces have reflected so far, then regular
  // steps averaged by their sample weights. The second bound matters where most of the
  // emitted power dies at once (scenes/stress/mirror-room: 99% in a black tube): there the
  // first bounce alone left 0.64% of the emitted power unshot, about all of the room's
  // reflected light, and regular steps averaged from that one-bounce start stayed 40% dark.
  // Why 0.1% and not the literature's 1%: the incremental result counts in the regular
  // average with all its particles, and each regular step makes up only one more bounce of
  // what was left unshot, so that light stays missing. At 1% the kitchen's `final` indirect
  // light came out 2.7% (red) to 1.6% (blue) below `guided`'s, and the closed furnace's mean
  // -0.15% (rho 0.5) and -0.84% (rho 0.9); at 0.1% 1.2% to 1.1%, -0.02% and -0.08%, and the
  // 1M-triangle country kitchen's pass 1 took about 0.5 s more (16 iterations instead of 10;
  // each iteration's bookkeeping has since become cheaper, see active_sets.h).
  double incrementalUnshotFraction = 0.001;
  uint32_t maxIterations = 200;

  int maxSpecularDepth = 16;  // mirror / glass bounces a particle may take
  bool useClusters = true;    // clusters above the patches (receive and shoot through them)
  // Link memory bound: per receiver element, at most this many links; the weakest are
  // merged into their source's parent until the cap holds.
  uint32_t maxLinksPerElement = 24;
};

}  // namespace twopass
