// How the two-pass methods turn a request into pass-1 settings: the particle and time
// limits, and the split of a time budget B between the passes (`twopass render --time`, batch
// frames and the speed-against-accuracy chart all go through here).
#pragma once

#include <optional>
#include <string>

#include "pass1_solution/pass1_settings.h"
#include "pass1_solution/pass1_solution.h"
#include "pass2_gather/pass2_settings.h"
#include "render/render_request.h"

namespace twopass {

// Pass 1 gets share x B and may run on to kIncrementalShare x B to finish its incremental
// phase (an image with most of the light unshot is far too dark; one with fewer samples is
// only noisier); pass 2 gets what is left, its tables included. Guided's pass 1 is only a
// guide: a smaller share and smaller iterations. Measured: bench/SPEED_ACCURACY.md,
// "TwoPassBudget".
struct TwoPassBudget {
  static constexpr double kIncrementalShare = 0.75;
  static constexpr double kFinalShare = 0.25, kGuidedShare = 0.1;
  static constexpr uint64_t kGuidedParticlesPerIteration = 50'000;
  static constexpr double share(GatherMode mode) { return mode == GatherMode::Guided ? kGuidedShare : kFinalShare; }
};

// Pass-1 settings for `request` within `timeBudgetSeconds` (0: by particles alone), with the
// incremental phase allowed to run on to `incrementalTimeBudgetSeconds`; `gather`: the mode
// the solution is for (guided's iterations are smaller), none for the first-pass image.
Pass1Settings pass1SettingsFor(const Pass1Request& request, uint64_t seed, double timeBudgetSeconds,
                               double incrementalTimeBudgetSeconds = 0,
                               std::optional<GatherMode> gather = std::nullopt);

// A warning for a pass 1 that stopped (time budget, particle budget, iteration limit or
// cancellation) before its incremental phase brought the unshot power under its threshold:
// the solution lacks that light. It says what would finish it: the steps still needed (from
// the decay of the unshot power, about the albedo) and a particle budget or time that holds
// them. Empty when it finished.
std::string pass1UnfinishedWarning(const Pass1Solution& solution, bool interrupted);

// A warning for a pass 1 that its memory limit held back (pass1_hmcr/memory_budget.h): what
// stopped (refinement, links, iteration size), and a limit under which nothing would have.
// Empty when the limit never bound (or for a loaded solution).
std::string pass1MemoryWarning(const Pass1Solution& solution);

// Both warnings of a computed pass 1, one per line of `warn`.
template <typename Warn>
void warnAboutPass1(const Pass1Solution& solution, bool interrupted, Warn&& warn) {
  for (const std::string& message : {pass1MemoryWarning(solution), pass1UnfinishedWarning(solution, interrupted)})
    if (!message.empty()) warn(message);
}

}  // namespace twopass
