// Pass 1 orchestration: stochastic Jacobi shooting (incremental steps, then regular steps
// averaged by sample weight) over the lazily refined element hierarchy.
#pragma once

#include <cstdint>
#include <functional>

#include "core/cancel.h"
#include "core/progress.h"
#include "pass1_solution/pass1_settings.h"
#include "pass1_solution/pass1_solution.h"

namespace twopass {

class RenderScene;

// Observer of the progressive solution, for a preview: called on the solver's thread after
// each iteration's push-pull (and refinement), with `iteration` counting from 1, when the
// solution is consistent (interior elements hold their children's averages, statistics and
// cluster sampling tables are current). The solution is only valid during the call; copy it
// to keep it. Corner values are not built: renderFirstPassImage builds its own table. Time
// spent in the callback counts towards Pass1Settings::timeBudgetSeconds.
using Pass1IterationCallback = std::function<void(const Pass1Solution& solution, uint32_t iteration)>;

// Runs pass 1 on the scene. Deterministic: the same scene and settings give a bit-identical
// solution whatever the number of threads (run it inside a tbb::task_arena to choose).
// Throws InputError on unusable settings or a scene without light.
// Cancellation stops after the current iteration; the solution is still consistent.
Pass1Solution solvePass1(const RenderScene& scene, const Pass1Settings& settings,
                         const ProgressCallback& progress = {}, const CancelToken* cancel = nullptr,
                         const Pass1IterationCallback& onIteration = {});

}  // namespace twopass
