// The text pass 1's progress line shows after each iteration.
#pragma once

#include <cstddef>
#include <string>

#include "pass1_solution/pass1_solution.h"

namespace twopass {

// 1234567 -> "1.23M", 4560 -> "4.6k", 12 -> "12".
std::string humanCount(double value);

// "iter 7 (regular), particles 1.20M, unshot 3.10%, elements 54.3k, links 81.0k, 12.3 MB".
std::string pass1IterationDetail(const Pass1Statistics& stats, bool incremental, size_t elements, size_t links,
                                 size_t bytes);

}  // namespace twopass
