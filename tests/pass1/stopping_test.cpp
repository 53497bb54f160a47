// How pass 1 stops: the convergence criterion of the regular phase (it stops, a tighter
// threshold takes more particles, the error estimate matches the actual error), the cancel
// token (from the iteration observer or another thread: prompt, consistent, balanced,
// saved and loaded) and the time budget (what a run reports when it ran out of time).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <thread>

#include "core/cancel.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_solution/solution_file.h"
#include "pass1_test_scenes.h"
#include "scene/scene_builder.h"

namespace twopass {
namespace {

// A closed box of albedo 0.5 emitting radiance 1 / pi (exitance 1): B = 1 / (1 - 0.5) = 2
// everywhere (the furnace of REFERENCES.md).
SceneDescription furnace() {
  SceneDescription d;
  addMaterial(d, pass1test::diffuse(Rgb(0.5f), Rgb(kInvPi)));
  addBox(d, {0, 0, 0}, {1, 1, 1}, 0, true, "room");
  return d;
}

// Area-weighted mean over the diffuse leaves of sum-of-RGB / 3.
double meanLeafRadiosity(const Pass1Solution& s) {
  double sum = 0, area = 0;
  const auto& elements = s.hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && s.hierarchy.patches()[elements[e].patch].diffuse) {
      sum += double(elements[e].area) * sumComponents(s.radiosity[e]) / 3.0;
      area += elements[e].area;
    }
  return sum / area;
}

// Area-weighted mean of |B - truth| / truth over the leaves (sum of RGB / 3).
double leafRelativeError(const Pass1Solution& s, double truth) {
  double sum = 0, area = 0;
  const auto& elements = s.hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf()) {
      sum += double(elements[e].area) * std::fabs(sumComponents(s.radiosity[e]) / 3.0 - truth);
      area += elements[e].area;
    }
  return sum / area / truth;
}

// Emitted = absorbed + escaped + unshot, the bookkeeping of the incremental phase.
double energyImbalance(const Pass1Statistics& st) {
  return std::fabs(st.emittedPower - st.absorbedPower - st.escapedPower - st.unshotPower) / st.emittedPower;
}

void expectSameSolution(const Pass1Solution& a, const Pass1Solution& b) {
  ASSERT_EQ(a.radiosity.size(), b.radiosity.size());
  for (size_t i = 0; i < a.radiosity.size(); ++i) {
    ASSERT_EQ(a.radiosity[i], b.radiosity[i]) << "element " << i;
    ASSERT_EQ(a.irradiance[i], b.irradiance[i]) << "element " << i;
  }
  EXPECT_EQ(a.statistics.iterations, b.statistics.iterations);
  EXPECT_EQ(a.statistics.particles, b.statistics.particles);
  EXPECT_EQ(a.statistics.unshotFraction, b.statistics.unshotFraction);
}

// Saved and loaded again (as `name` in the build folder), the solution is the same.
void expectRoundTrip(const Pass1Solution& s, const RenderScene& scene, const std::string& name) {
  const auto file = std::filesystem::path(TWOPASS_BINARY_DIR) / name;
  saveSolution(s, file);
  expectSameSolution(s, loadSolution(file, scene));
  std::filesystem::remove(file);
}

Pass1Settings convergenceSettings(double threshold, uint64_t seed = 1) {
  Pass1Settings settings;
  settings.particles = 0;  // only the convergence criterion (and the iteration cap) binds
  settings.convergence = threshold;
  settings.particlesPerIteration = 20'000;
  settings.maxIterations = 400;
  settings.seed = seed;
  return settings;
}

TEST(Pass1Stopping, ConvergenceStopsTheRegularPhaseBelowTheThreshold) {
  RenderScene scene(furnace());
  const Pass1Solution s = solvePass1(scene, convergenceSettings(0.02));
  const Pass1Statistics& st = s.statistics;
  EXPECT_GT(st.iterations, st.incrementalIterations);  // the regular phase ran
  EXPECT_LT(st.iterations, 400u);                      // and stopped before the cap
  EXPECT_GT(st.relativeStandardError, 0.0);
  EXPECT_LT(st.relativeStandardError, 0.02);
  EXPECT_NEAR(meanLeafRadiosity(s), 2.0, 0.02);
}

TEST(Pass1Stopping, TighterConvergenceTakesMoreParticles) {
  RenderScene scene(furnace());
  const Pass1Solution loose = solvePass1(scene, convergenceSettings(0.04));
  const Pass1Solution tight = solvePass1(scene, convergenceSettings(0.01));
  std::printf("convergence 0.04: %llu particles (estimate %.4f); 0.01: %llu particles (estimate %.4f)\n",
              (unsigned long long)loose.statistics.particles, loose.statistics.relativeStandardError,
              (unsigned long long)tight.statistics.particles, tight.statistics.relativeStandardError);
  EXPECT_LT(tight.statistics.relativeStandardError, 0.01);
  // The estimate falls as 1 / sqrt(particles): a quarter of the error takes ~16x (at least 4x).
  EXPECT_GT(tight.statistics.particles, 4 * loose.statistics.particles);
  EXPECT_LT(tight.statistics.iterations, 400u);
}

// The estimate (Pass1Statistics::relativeStandardError) against the actual error over
// seeds. In the closed furnace the area-weighted mean is exact for every seed (each
// particle's power lands somewhere), so the estimate can only describe the leaves' error:
// measured (4 seeds, 400k particles) 0.0129 against an actual area-weighted mean |B - 2| / 2
// of 0.0305 over the leaves, 2.4 times optimistic; hence the factor-of-3 band.
TEST(Pass1Stopping, ErrorEstimateIsWithinAFactorOfThreeOfTheActualLeafError) {
  RenderScene scene(furnace());
  const int seeds = 4;
  double estimate = 0, actual = 0, lowestMean = 1e9, highestMean = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    Pass1Settings settings;
    settings.particles = 400'000;
    settings.particlesPerIteration = 20'000;
    settings.seed = uint64_t(seed);
    const Pass1Solution s = solvePass1(scene, settings);
    ASSERT_GT(s.statistics.iterations, s.statistics.incrementalIterations);
    estimate += s.statistics.relativeStandardError / seeds;
    actual += leafRelativeError(s, 2.0) / seeds;
    lowestMean = std::min(lowestMean, meanLeafRadiosity(s));
    highestMean = std::max(highestMean, meanLeafRadiosity(s));
  }
  std::printf("furnace: estimate %.5f, actual leaf error %.5f (ratio %.2f), mean over seeds %.6f..%.6f\n", estimate,
              actual, actual / estimate, lowestMean, highestMean);
  EXPECT_GT(estimate, actual / 3);
  EXPECT_LT(estimate, actual * 3);
  // The mean itself does not vary with the seed (to float sums): the estimate is not its error.
  EXPECT_LT(highestMean - lowestMean, 1e-4 * highestMean);
}

Pass1Settings longIncrementalSolve() {
  Pass1Settings settings;
  settings.particles = 50'000'000;  // far more than any test waits for
  settings.particlesPerIteration = 20'000;
  settings.incrementalUnshotFraction = 1e-9;  // stays incremental: the bookkeeping holds throughout
  settings.maxIterations = 100'000;
  return settings;
}

// Cancelled from the observer after iteration 3: the solver stops before iteration 4, the
// solution is consistent (push-pull done, energy balanced) and survives a file round trip.
TEST(Pass1Stopping, CancelFromTheIterationObserverStopsAfterThatIteration) {
  RenderScene scene(furnace());
  CancelToken cancel;
  uint32_t lastSeen = 0;
  const Pass1Solution s = solvePass1(scene, longIncrementalSolve(), {}, &cancel,
                                     [&](const Pass1Solution&, uint32_t iteration) {
                                       lastSeen = iteration;
                                       if (iteration == 3) cancel.cancel();
                                     });
  EXPECT_EQ(lastSeen, 3u);
  EXPECT_EQ(s.statistics.iterations, 3u);
  EXPECT_EQ(s.statistics.incrementalIterations, 3u);
  EXPECT_LT(s.statistics.particles, 100'000u);
  EXPECT_LT(pass1test::worstPullError(s), 1e-5);
  EXPECT_LT(energyImbalance(s.statistics), 1e-6);
  // Unfinished, and visibly so: after three incremental steps at albedo 0.5, 0.5^3 of the
  // emitted power is still to be shot.
  EXPECT_GT(s.statistics.unshotFraction, s.settings.incrementalUnshotFraction);
  EXPECT_NEAR(s.statistics.unshotFraction, 0.125, 0.02);
  expectRoundTrip(s, scene, "pass1_stopping_cancelled.p1");
}

// Cancelled from another thread while iterating: the progress report of iteration 2 wakes
// a canceller thread and waits until it has cancelled (so the test does not depend on how
// fast that thread is scheduled); the solver stops before iteration 3, consistent and
// balanced.
TEST(Pass1Stopping, CancelFromAnotherThreadStopsBeforeTheNextIteration) {
  RenderScene scene(furnace());
  CancelToken cancel;
  std::atomic<uint32_t> reported{0};
  std::thread canceller([&] {
    while (reported.load() < 2) std::this_thread::yield();
    cancel.cancel();
  });
  const Pass1Solution s = solvePass1(
      scene, longIncrementalSolve(),
      [&](const ProgressUpdate&) {
        if (reported.fetch_add(1) + 1 == 2)
          while (!cancel.cancelled()) std::this_thread::yield();
      },
      &cancel);
  canceller.join();
  EXPECT_EQ(s.statistics.iterations, 2u);
  EXPECT_LT(pass1test::worstPullError(s), 1e-5);
  EXPECT_LT(energyImbalance(s.statistics), 1e-6);
  EXPECT_NEAR(s.statistics.unshotFraction, 0.25, 0.02);  // 0.5^2 still to shoot
}

// Cancelled before it starts: nothing is shot, and the statistics say so (all the emitted
// power unshot, radiosity = emission).
TEST(Pass1Stopping, CancelBeforeTheFirstIterationReportsEverythingUnshot) {
  RenderScene scene(furnace());
  CancelToken cancel;
  cancel.cancel();
  const Pass1Solution s = solvePass1(scene, longIncrementalSolve(), {}, &cancel);
  EXPECT_EQ(s.statistics.iterations, 0u);
  EXPECT_EQ(s.statistics.particles, 0u);
  EXPECT_DOUBLE_EQ(s.statistics.unshotFraction, 1.0);
  EXPECT_LT(energyImbalance(s.statistics), 1e-6);
  EXPECT_NEAR(meanLeafRadiosity(s), 1.0, 1e-6);  // the emission alone
}

// A time budget alone (no particle budget): with room to spare the incremental phase
// finishes and the regular phase runs until the iteration cap.
TEST(Pass1Stopping, TimeBudgetWithRoomFinishesTheIncrementalPhase) {
  RenderScene scene(furnace());
  Pass1Settings settings;
  settings.particles = 0;
  settings.timeBudgetSeconds = 120;  // generous: the run takes well under a second
  settings.particlesPerIteration = 20'000;
  settings.maxIterations = 12;
  const Pass1Solution s = solvePass1(scene, settings);
  EXPECT_EQ(s.statistics.iterations, 12u);
  EXPECT_LT(s.statistics.incrementalIterations, 12u);
  EXPECT_LT(s.statistics.unshotFraction, settings.incrementalUnshotFraction);
  EXPECT_LT(energyImbalance(s.statistics), 1e-6);
  EXPECT_NEAR(meanLeafRadiosity(s), 2.0, 0.01);
}

// A budget already spent when the first iteration would start (building the hierarchy takes
// longer than a nanosecond): the solver stops at once and its statistics show nothing shot.
// There is no explicit "out of time" flag: iterations == 0 and unshotFraction (1 here, above
// incrementalUnshotFraction whenever the incremental phase did not finish) are the report.
TEST(Pass1Stopping, ExhaustedTimeBudgetReportsTheUnfinishedIncrementalPhase) {
  RenderScene scene(furnace());
  Pass1Settings settings;
  settings.particles = 0;
  settings.timeBudgetSeconds = 1e-9;
  const Pass1Solution s = solvePass1(scene, settings);
  EXPECT_EQ(s.statistics.iterations, 0u);
  EXPECT_DOUBLE_EQ(s.statistics.unshotFraction, 1.0);
  EXPECT_GT(s.statistics.unshotFraction, s.settings.incrementalUnshotFraction);
  EXPECT_LT(energyImbalance(s.statistics), 1e-6);
  expectRoundTrip(s, scene, "pass1_stopping_no_time.p1");
}

// The same spent budget with room for the incremental phase (incrementalTimeBudgetSeconds,
// as `twopass render --time` gives it): the light is distributed, then the regular phase,
// bound by the spent budget, does not start.
TEST(Pass1Stopping, IncrementalPhaseMayRunOnPastAShortBudget) {
  RenderScene scene(furnace());
  Pass1Settings settings;
  settings.particles = 0;
  settings.timeBudgetSeconds = 1e-9;
  settings.incrementalTimeBudgetSeconds = 120;  // generous: the phase takes well under a second
  settings.particlesPerIteration = 20'000;
  const Pass1Solution s = solvePass1(scene, settings);
  EXPECT_GT(s.statistics.iterations, 1u);
  EXPECT_EQ(s.statistics.iterations, s.statistics.incrementalIterations);
  EXPECT_LT(s.statistics.unshotFraction, settings.incrementalUnshotFraction);
  EXPECT_LT(energyImbalance(s.statistics), 1e-6);
}

// How many particles a time-bounded iteration shoots: timedParticlesPerIteration, and at least
// one per patch unless timedIterationsCoverPatches is off (guided's pass 1, pass2_settings.h).
// One iteration of the furnace with 1,200 small tiles floating in it, so that the patch count
// is above the per-iteration number.
TEST(Pass1Stopping, TimedIterationsCoverEveryPatchUnlessTurnedOff) {
  SceneDescription d = furnace();
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 30; ++j) {
      const float x = 0.05f + 0.0225f * float(i), z = 0.1f + 0.025f * float(j), y = 0.3f + 0.01f * float(i % 7);
      addQuad(d, {x, y, z}, {x + 0.01f, y, z}, {x + 0.01f, y, z + 0.01f}, {x, y, z + 0.01f}, 0, "tile");
    }
  RenderScene scene(d);
  Pass1Settings settings;
  settings.particles = 0;
  settings.timeBudgetSeconds = 120;  // generous: one iteration takes well under a second
  settings.maxIterations = 1;
  settings.timedParticlesPerIteration = 1'000;
  const Pass1Solution covering = solvePass1(scene, settings);
  const uint64_t patches = covering.hierarchy.patches().size();
  ASSERT_GT(patches, 1'200u);
  EXPECT_EQ(covering.statistics.particles, patches);
  EXPECT_EQ(covering.settings.particlesPerIteration, patches);
  settings.timedIterationsCoverPatches = false;
  const Pass1Solution guide = solvePass1(scene, settings);
  EXPECT_EQ(guide.statistics.particles, 1'000u);
  EXPECT_EQ(guide.settings.particlesPerIteration, 1'000u);
  EXPECT_LT(energyImbalance(guide.statistics), 1e-6);
}

}  // namespace
}  // namespace twopass
