#include "render/two_pass_budget.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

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
  if (request.memoryLimitBytes) settings.memoryLimitBytes = *request.memoryLimitBytes;
  if (gather == GatherMode::Guided) {
    settings.timedParticlesPerIteration = TwoPassBudget::kGuidedParticlesPerIteration;
    settings.timedIterationsCoverPatches = false;
  }
  return settings;
}

namespace {

// 123456 -> 130000: a count to suggest.
uint64_t roundUpTwoDigits(double value) {
  double unit = 1;
  while (value / unit >= 100) unit *= 10;
  return uint64_t(std::ceil(value / unit) * unit);
}

}  // namespace

std::string pass1UnfinishedWarning(const Pass1Solution& solution, bool interrupted) {
  const Pass1Statistics& s = solution.statistics;
  const Pass1Settings& used = solution.settings;
  if (!(s.unshotFraction >= used.incrementalUnshotFraction)) return {};
  std::ostringstream message;
  message.precision(3);
  // Which limit ended it (a particle budget can run out before the incremental phase ends too).
  const bool byParticles = used.particles > 0 && s.particles >= used.particles;
  const bool byIterations = !byParticles && s.iterations >= used.maxIterations;
  const char* limit = interrupted    ? "(interrupted)"
                      : byParticles  ? "by its particle budget"
                      : byIterations ? "at its iteration limit"
                                     : "by its time budget";
  message << "pass 1 stopped " << limit << " after " << s.iterations << " iterations with " << 100 * s.unshotFraction
          << "% of the emitted power not yet distributed (the incremental phase goes on to "
          << 100 * used.incrementalUnshotFraction
          << "%): the first-pass image lacks that light, and 'final' traces on from what is unshot to make it up, "
             "at a cost in time and noise";
  if (s.incrementalIterationsLeft == 0) return message.str();  // no plan was made
  // What would finish it: the steps follow from the albedo, not the budget (incremental_plan.h).
  message << ". Each incremental step leaves about " << s.unshotDecay
          << " of the unshot power (the mean albedo the light meets), so the phase needs about "
          << s.incrementalIterationsLeft << " more steps";
  if (byIterations) {
    message << ", past the limit of " << used.maxIterations << " iterations";
  } else if (interrupted) {
    message << " and " << s.incrementalParticlesLeft << " particles";
  } else if (byParticles) {
    // The phase takes its share of a budget that holds its steps (more particles per step
    // only where they fit), else all of it: a budget that holds the smallest steps in its
    // share finishes it with room for regular steps.
    const double share = std::clamp(used.incrementalParticleShare, 0.01, 1.0);
    const double needed = std::max(2.0 * double(used.particles), double(s.incrementalMinimumParticles) / share);
    message << " (" << s.incrementalIterations + s.incrementalIterationsLeft << " in all), at least "
            << s.incrementalMinimumParticles << " particles: give --particles " << roundUpTwoDigits(needed)
            << " or more";
  } else {
    const double rate = s.seconds > 0 ? double(s.particles) / s.seconds : 0;
    message << " and " << s.incrementalParticlesLeft << " particles";
    if (rate > 0) message << " (about " << double(s.incrementalParticlesLeft) / rate << " s more at this run's rate)";
    message << ": give more --time (final and guided: or a larger --pass1-share)";
  }
  return message.str();
}

std::string pass1MemoryWarning(const Pass1Solution& solution) {
  const Pass1Statistics& s = solution.statistics;
  if (s.splitsRefused == 0 && s.loweredLinkCap == 0 && s.iterationsShortened == 0) return {};
  auto megabytes = [](uint64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB"; };
  std::vector<std::string> stopped;
  if (s.splitsRefused > 0)
    stopped.push_back("stopped refining at " + std::to_string(solution.hierarchy.elements().size()) + " elements (" +
                      std::to_string(s.splitsRefused) + " leaves left unsplit)");
  if (s.loweredLinkCap > 0)
    stopped.push_back("capped links at " + std::to_string(s.loweredLinkCap) + " per receiver instead of " +
                      std::to_string(solution.settings.maxLinksPerElement));
  if (s.iterationsShortened > 0)
    stopped.push_back("shot fewer particles in " + std::to_string(s.iterationsShortened) + " iterations");
  std::string list;
  for (size_t k = 0; k < stopped.size(); ++k) list += (k == 0 ? "" : k + 1 == stopped.size() ? " and " : ", ") + stopped[k];
  return "pass 1 reached its memory limit of " + megabytes(s.memoryLimit) + " (--memory-limit): it " + list +
         "; the solution is coarser than asked. A limit of at least " + megabytes(s.memoryWanted) +
         " would have let it refine as asked";
}

}  // namespace twopass
