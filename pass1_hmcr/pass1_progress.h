// What pass 1's progress line shows after each iteration.
#pragma once

#include <cstddef>
#include <string>

#include "core/progress.h"
#include "pass1_solution/pass1_solution.h"

namespace twopass {

// 1234567 -> "1.23M", 4560 -> "4.6k", 12 -> "12".
std::string humanCount(double value);

// "iter 7 (regular), particles 1.20M, unshot 3.10%, elements 54.3k, links 81.0k, 12.3 MB".
std::string pass1IterationDetail(const Pass1Statistics& stats, bool incremental, size_t elements, size_t links,
                                 size_t bytes);

// The update after an iteration: stage "pass1", the fraction of the particle or time budget
// used (whichever is further), and the detail above.
ProgressUpdate pass1ProgressUpdate(const Pass1Solution& solution, bool incremental);

// Adds each phase's time (Pass1Statistics' three clocks) since the last mark.
class PhaseClock {
 public:
  explicit PhaseClock(Pass1Statistics& stats);
  void mark(double Pass1PhaseSeconds::*phase, double wallSeconds);  // wall: since the solve began

 private:
  Pass1Statistics& stats_;
  double wall_ = 0, process_, caller_;
};

}  // namespace twopass
