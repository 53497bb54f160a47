// How long-running work reports progress without knowing about terminals: the CLI turns
// these updates into a progress bar, plain lines, or nothing (--quiet).
#pragma once

#include <functional>
#include <string>

namespace twopass {

struct ProgressUpdate {
  std::string stage;     // e.g. "path", "pass1", "pass2"
  double fraction = 0;   // 0..1 of the stage's budget (samples or time, whichever binds)
  std::string detail;    // short status, e.g. "spp 12/64" or "iter 3, unshot 4.1%"
};

// May be called from any thread; implementations must be thread-safe and cheap.
using ProgressCallback = std::function<void(const ProgressUpdate&)>;

}  // namespace twopass
