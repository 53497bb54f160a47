// What every command that renders or solves shares: loading the scene with its warnings
// printed, the thread limit, and the pass-1 settings from the command line.
#pragma once

#include <tbb/global_control.h>

#include <memory>

#include "cli/options.h"
#include "pass1_hmcr/pass1_settings.h"
#include "pass1_hmcr/pass1_solution.h"
#include "scene/scene_description.h"

namespace twopass::cli {

SceneDescription loadSceneWithWarnings(const std::filesystem::path& scene, bool allowExternalFiles);

// Limits TBB to `threads` workers for the lifetime of the returned object (0: all cores).
std::unique_ptr<tbb::global_control> limitThreads(int threads);

// `incrementalTimeBudgetSeconds`: how far a time-bounded pass 1 may run on to finish its
// incremental phase (Pass1Settings).
Pass1Settings makePass1Settings(const Pass1Options& options, double timeBudgetSeconds, uint64_t seed,
                                double incrementalTimeBudgetSeconds = 0);

// Warns on stderr when pass 1 stopped (time budget or Ctrl-C) before its incremental phase
// brought the unshot power under its threshold: the solution then lacks that light (the
// first pass is dark, final mode biased low by about that fraction). Returns whether it warned.
bool warnIfPass1Unfinished(const Pass1Solution& solution, bool interrupted);

}  // namespace twopass::cli
