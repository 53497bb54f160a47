// Error kinds and the exit codes the `twopass` command maps them to.
#pragma once

#include <stdexcept>
#include <string>

namespace twopass {

enum ExitCode : int { kExitOk = 0, kExitBadInput = 1, kExitSystemError = 2, kExitInterrupted = 3 };

// Bad scene or bad options: the message names the file and the place in it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// I/O failure, out of memory, a library refusing to work.
class SystemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace twopass
