// The sbatch scripts of `twopass farm slurm`: pass 1 as one job that writes the solution into
// the shared folder, then the frames as an array job (--dependency=afterok on pass 1), task i
// rendering chunk i with `twopass render --frames CHUNK --pass1 SOLUTION`, which skips the
// frames already complete. Only text here; cli/command_farm.cpp writes and submits it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/farm_options.h"

namespace twopass::cli {

struct SlurmScript {
  std::filesystem::path path;  // in the shared folder
  std::string text;
};

struct SlurmBatch {
  bool hasPassOne = false;  // false: --method path, or --pass1 FILE given
  SlurmScript passOne;      // when hasPassOne
  SlurmScript frames;
  std::filesystem::path solution;  // what the frames read (the pass-1 job's output, or --pass1); empty for path
  std::filesystem::path logs;      // the logs/ folder of the shared folder
  std::vector<std::vector<int64_t>> chunks;  // task i renders chunks[i]
};

// `frames` in consecutive pieces of `chunk` (the last may be shorter), in their order.
std::vector<std::vector<int64_t>> frameChunks(const std::vector<int64_t>& frames, size_t chunk);

// `text` in single quotes for bash, each ' written '\''.
std::string shellQuoted(const std::string& text);
// `text` as one bash word: as it is when it holds only characters bash leaves alone, else quoted.
std::string shellWord(const std::string& text);

// The scripts for `options`; `twopass` is the executable the nodes run (the same path: a
// shared install), `commandLine` what the user typed, recorded at the top of each script.
// The solution's name carries a hash of the scene path and the pass-1 options, so that a
// submission with other pass-1 options computes its own and the same one resumes.
SlurmBatch makeSlurmBatch(const FarmOptions& options, const std::filesystem::path& twopass,
                          const std::string& commandLine);

}  // namespace twopass::cli
