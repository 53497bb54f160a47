// `twopass farm slurm SCENE --frames LIST --chunk N [-o PATTERN] [farm options] [render options]`:
// the command line of a farm submission. The farm's own options are parsed here; every other
// option is a render option, checked by the render parser exactly as each task will run it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/options.h"

namespace twopass::cli {

struct FarmOptions {
  std::filesystem::path scene;  // absolute
  std::vector<int64_t> frames;  // --frames, in order
  size_t chunk = 1;             // frames per array task (Blender farms' "chunk size")
  std::filesystem::path shared; // absolute; scripts, logs and the pass-1 solution go here
  std::string partition;        // empty: the cluster's default
  std::string timeLimit;        // --time-limit, Slurm's format; empty: the partition's default
  int cpusPerTask = 0;          // 0: Slurm's default (1)
  int maxRunning = 0;           // array tasks running at once; 0: no limit
  std::vector<std::string> sbatchArgs;  // passed to both sbatch calls as they are
  bool dryRun = false;          // write the scripts, print the sbatch commands, submit nothing
  RenderOptions render;  // the render options given (parsed with --frames)
  // Those of them that pass 1 reads: --seed, --threads, --allow-external-files, --quiet and
  // the options that tune a computed pass 1 (--particles, --eps, --min-area), which the
  // render tasks do not get: they load the solution.
  std::vector<std::string> passOneArgs;
  // The render options as given (paths made absolute) without the pass-1 tuning, the scene
  // and --frames: what every render task runs with.
  std::vector<std::string> taskRenderArgs;
};

// Throws InputError naming the option at fault: an unknown scheduler, a missing scene or
// --frames, chunk 0, a malformed --time-limit or --sbatch-arg, an output pattern without a
// frame placeholder for several frames, any render option the render command refuses.
// Checks no file; see checkFarmFiles.
FarmOptions parseFarmOptions(const std::vector<std::string>& args);

// The files a submission needs, checked before anything is written: the scene is a
// readable file, --pass1 (when given) exists, each output folder exists and is writable, the
// shared folder is (or can be made) a writable folder. Throws InputError naming the path.
void checkFarmFiles(const FarmOptions& options);

// Whether the batch needs a pass-1 job: a two-pass method without --pass1 FILE.
bool farmComputesPassOne(const FarmOptions& options);

std::string farmUsage();  // the synopsis
std::vector<std::pair<std::string, std::string>> farmOptionHelp();  // each farm option and its help

}  // namespace twopass::cli
