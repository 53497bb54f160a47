#include "render/two_pass_budget.h"

#include <sstream>

namespace twopass {

Pass1Settings pass1SettingsFor(const Pass1Request& request, uint64_t seed, double timeBudgetSeconds,
                               double incrementalTimeBudgetSeconds, std::optional<GatherMode> gather) {
  Pass1Settings settings;
  settings.seed = seed;
  settings.timeBudgetSeconds = timeBudgetSeconds;
  settings.incrementalTimeBudgetSeconds = incrementalTimeBudgetSeconds;
  // A time budget alone decides when to stop; an explicit particle count is a second limit.
  settings.particles = request.particles.value_or(timeBudgetSeconds > 0 ? 0 : settings.particles);
  if (request.eps) settings.eps = *request.eps;
  if (request.minAreaFraction) settings.minAreaFraction = *request.minAreaFraction;
  if (gather == GatherMode::Guided) {
    settings.timedParticlesPerIteration = TwoPassBudget::kGuidedParticlesPerIteration;
    settings.timedIterationsCoverPatches = false;
  }
  return settings;
}

std::string pass1UnfinishedWarning(const Pass1Solution& solution, bool interrupted) {
  const Pass1Statistics& s = solution.statistics;
  if (!(s.unshotFraction >= solution.settings.incrementalUnshotFraction)) return {};
  std::ostringstream message;
  message.precision(3);
  // A particle budget can run out before the incremental phase ends too (--particles).
  const bool byParticles = solution.settings.particles > 0 && s.particles >= solution.settings.particles;
  message << "pass 1 stopped "
          << (interrupted ? "(interrupted)" : byParticles ? "by its particle budget" : "by its time budget") << " after "
          << s.iterations << " iterations with " << 100 * s.unshotFraction
          << "% of the emitted power not yet distributed (the incremental phase goes on to "
          << 100 * solution.settings.incrementalUnshotFraction
          << "%): the first pass lacks that light and 'final' comes out darker; give more --time, a "
             "larger --pass1-share, or --particles";
  return message.str();
}

}  // namespace twopass
