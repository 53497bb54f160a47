// `twopass farm slurm`: check everything, write the sbatch scripts into the shared folder,
// submit pass 1, then the frames' array job after it, and print the job ids.
#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "cli/farm_options.h"
#include "cli/farm_slurm.h"
#include "cli/run_program.h"
#include "core/error.h"

namespace twopass::cli {
namespace {

namespace fs = std::filesystem;

// Written beside its place and renamed into it: a script is whole or the old one.
void writeScript(const SlurmScript& script) {
  // Appended piece by piece: `"." + std::string` trips a GCC 12 -Wrestrict false positive.
  std::string name = ".";
  name += script.path.filename().string();
  name += ".tmp-" + std::to_string(getpid());
  const fs::path temporary = script.path.parent_path() / name;
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << script.text;
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw SystemError("cannot write '" + script.path.string() + "'");
    }
  }
  std::error_code error;
  fs::rename(temporary, script.path, error);
  if (error) {
    fs::remove(temporary, error);
    throw SystemError("cannot write '" + script.path.string() + "': " + error.message());
  }
}

std::string shellLine(const std::vector<std::string>& words) {
  std::string line;
  for (const std::string& word : words) {
    if (!line.empty()) line += ' ';
    line += shellWord(word);
  }
  return line;
}

// sbatch --parsable prints "ID" or "ID;CLUSTER".
std::string submit(const std::vector<std::string>& command, const std::string& what) {
  const ProgramResult result = runProgram(command);
  std::string id = result.out.substr(0, result.out.find_first_of(";\n"));
  if (result.exitCode != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw SystemError("sbatch did not submit " + what + " (exit " + std::to_string(result.exitCode) +
                      (id.empty() ? "" : ", printed '" + id + "'") + "): " + shellLine(command));
  return id;
}

}  // namespace

int runFarm(const std::vector<std::string>& args) {
  const FarmOptions options = parseFarmOptions(args);
  checkFarmFiles(options);
  const std::optional<fs::path> sbatch = findOnPath("sbatch");
  if (!sbatch && !options.dryRun)
    throw InputError("sbatch not found on PATH: twopass farm slurm submits from a Slurm host (--dry-run writes the "
                     "scripts without submitting)");
  std::error_code error;
  const fs::path twopass = fs::read_symlink("/proc/self/exe", error);
  if (error) throw SystemError("cannot find the twopass executable (/proc/self/exe): " + error.message());
  std::vector<std::string> typed = {"twopass", "farm"};
  typed.insert(typed.end(), args.begin(), args.end());
  const SlurmBatch batch = makeSlurmBatch(options, twopass, shellLine(typed));

  fs::create_directories(batch.logs, error);
  if (error) throw SystemError("cannot make '" + batch.logs.string() + "': " + error.message());
  if (batch.hasPassOne) writeScript(batch.passOne);
  writeScript(batch.frames);

  // A solution an earlier submission finished is read as it is: no pass-1 job.
  const bool solutionExists = fs::is_regular_file(batch.solution, error) && fs::file_size(batch.solution, error) > 0;
  const bool passOneJob = batch.hasPassOne && !solutionExists;
  std::vector<std::string> passOneCommand = {"sbatch", "--parsable"}, framesCommand = passOneCommand;
  passOneCommand.insert(passOneCommand.end(), options.sbatchArgs.begin(), options.sbatchArgs.end());
  passOneCommand.push_back(batch.passOne.path.string());
  framesCommand.insert(framesCommand.end(), options.sbatchArgs.begin(), options.sbatchArgs.end());
  const size_t frames = options.frames.size();
  const std::string tasks = std::to_string(batch.chunks.size()) + (batch.chunks.size() == 1 ? " task (" : " tasks (") +
                            std::to_string(frames) + (frames == 1 ? " frame, " : " frames, ") +
                            std::to_string(options.chunk) + " per task)";
  if (options.dryRun) {
    if (passOneJob) {
      std::cout << "dry run: " << shellLine(passOneCommand) << "\n";
      framesCommand.push_back("--dependency=afterok:PASS1_JOB");
    }
    framesCommand.push_back(batch.frames.path.string());
    std::cout << "dry run: " << shellLine(framesCommand) << "\nframes: " << tasks << "; nothing submitted\n";
    return kExitOk;
  }
  std::string passOneId;
  if (passOneJob) {
    passOneId = submit(passOneCommand, "pass 1");
    std::cout << "pass1 job " << passOneId << ": " << batch.passOne.path.string() << ", writes "
              << batch.solution.string() << "\n" << std::flush;
    framesCommand.push_back("--dependency=afterok:" + passOneId);
  } else if (batch.hasPassOne) {
    std::cout << "pass1: " << batch.solution.string() << " exists (an earlier submission made it): no pass-1 job\n";
  }
  framesCommand.push_back(batch.frames.path.string());
  std::string framesId;
  try {
    framesId = submit(framesCommand, "the frames");
  } catch (const SystemError&) {
    // Alone, pass 1 would run for nothing.
    if (!passOneId.empty() && findOnPath("scancel")) {
      runProgram({"scancel", passOneId});
      std::cerr << "twopass: cancelled pass1 job " << passOneId << "\n";
    }
    throw;
  }
  std::cout << "frames job " << framesId << ": " << batch.frames.path.string() << ", " << tasks
            << (passOneId.empty() ? "" : ", after job " + passOneId + " succeeds") << "\n"
            << "logs: " << batch.logs.string() << "/\n";
  return kExitOk;
}

}  // namespace twopass::cli
