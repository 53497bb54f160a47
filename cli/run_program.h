// Running another program (sbatch, scancel) the way a shell would, without a shell: the
// arguments go through as they are, whatever quotes or spaces they hold.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace twopass::cli {

struct ProgramResult {
  int exitCode = -1;  // -1: ended by a signal
  std::string out;    // its standard output; its standard error goes to ours
};

// The program's path as the shell's PATH lookup finds it; none when not found.
std::optional<std::filesystem::path> findOnPath(const std::string& program);

// Runs `command` (command[0] looked up on PATH), waits for it, returns its exit code and
// output. SystemError when it cannot be started.
ProgramResult runProgram(const std::vector<std::string>& command);

}  // namespace twopass::cli
