#include "cli/farm_slurm.h"

#include <cstdio>

#include "cli/render_frames.h"

namespace twopass::cli {
namespace {

namespace fs = std::filesystem;

// The scene's name as it goes into job and file names: letters, digits, '-', '_' and '.'.
std::string batchName(const fs::path& scene) {
  std::string name = scene.stem().string();
  for (char& c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' ||
          c == '.'))
      c = '_';
  return name.empty() || name[0] == '.' ? "scene" + name : name;
}

// FNV-1a of the words, each ended by a 0 byte: stable across machines and builds.
std::string hashHex(const std::vector<std::string>& words) {
  uint64_t hash = 14695981039346656037ull;
  for (const std::string& word : words) {
    for (const char c : word) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    hash = hash * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%08llx", static_cast<unsigned long long>((hash >> 32) ^ (hash & 0xffffffffu)));
  return text;
}

std::string quotedWords(const std::vector<std::string>& words) {
  std::string text;
  for (const std::string& word : words) {
    text += ' ';
    text += shellWord(word);
  }
  return text;
}

// The #SBATCH lines both jobs share, after the job's name and log.
std::string sbatchHeader(const FarmOptions& options, const std::string& jobName, const fs::path& log) {
  std::string text = "#SBATCH --job-name=" + jobName + "\n#SBATCH --output=" + log.string() + "\n";
  if (!options.partition.empty()) text += "#SBATCH --partition=" + options.partition + "\n";
  if (!options.timeLimit.empty()) text += "#SBATCH --time=" + options.timeLimit + "\n";
  if (options.cpusPerTask > 0) text += "#SBATCH --cpus-per-task=" + std::to_string(options.cpusPerTask) + "\n";
  return text;
}

// Without --threads the job renders with the CPUs Slurm gave it, not every core of the node.
std::string threadsArgument(const FarmOptions& options) {
  return options.render.threads > 0 ? "" : " --threads \"${SLURM_CPUS_ON_NODE:-1}\"";
}

std::string commentLines(const std::string& commandLine, const std::vector<std::string>& sbatchArgs) {
  return "# Written by: " + commandLine + "\n# Submitted as: sbatch --parsable" + quotedWords(sbatchArgs) +
         " [--dependency=afterok:PASS1_JOB] THIS_SCRIPT\n";
}

std::string passOneText(const FarmOptions& options, const SlurmBatch& batch, const fs::path& twopass,
                        const std::string& commandLine, const std::string& name) {
  std::string hidden = ".";  // appended piece by piece: `"." + std::string` trips GCC 12's -Wrestrict
  hidden += batch.solution.stem().string();
  hidden += ".job-";
  const fs::path partial = options.shared / hidden;
  std::string text = "#!/bin/bash\n"
                     "# Pass 1 of a twopass farm batch: the view-independent solution, computed once for every\n"
                     "# frame. The frames' array job starts when this job succeeds.\n" +
                     commentLines(commandLine, options.sbatchArgs) +
                     sbatchHeader(options, "twopass-pass1-" + name, batch.logs / (name + ".pass1-%j.log"));
  text += "\nsolution=" + shellQuoted(batch.solution.string()) + "\n";
  text += "if [ -s \"$solution\" ]; then\n"
          "  echo \"twopass farm: $solution exists (an earlier submission made it): pass 1 skipped\"\n"
          "  exit 0\n"
          "fi\n";
  text += "# Written under a name of this job and moved into place only when complete: a cancelled or\n"
          "# failed pass 1 leaves no solution that a resubmission would take for finished.\n";
  text += "partial=" + shellQuoted(partial.string()) + "\"$SLURM_JOB_ID\".tp1\n";
  text += "# scancel's SIGTERM reaches twopass too; the shell waits for it, then cleans up.\n"
          "trap 'echo \"twopass farm: pass 1 cancelled\"' TERM\n";
  std::vector<std::string> command = {twopass.string(), "pass1", options.scene.string()};
  command.insert(command.end(), options.passOneArgs.begin(), options.passOneArgs.end());
  text += quotedWords(command).substr(1) + threadsArgument(options) + " -o \"$partial\"\n";
  text += "status=$?\n"
          "if [ \"$status\" -eq 0 ]; then mv -f \"$partial\" \"$solution\" || status=$?; fi\n"
          "rm -f \"$partial\"\n"
          "exit \"$status\"\n";
  return text;
}

std::string framesText(const FarmOptions& options, const SlurmBatch& batch, const fs::path& twopass,
                       const std::string& commandLine, const std::string& name) {
  std::string array = "0-" + std::to_string(batch.chunks.size() - 1);
  if (options.maxRunning > 0) array += "%" + std::to_string(options.maxRunning);
  std::string text = "#!/bin/bash\n"
                     "# The frames of a twopass farm batch: task i renders chunk i. Frames already complete are\n"
                     "# skipped, so submitting the batch again renders exactly the missing ones.\n" +
                     commentLines(commandLine, options.sbatchArgs) +
                     sbatchHeader(options, "twopass-frames-" + name, batch.logs / (name + ".frames-%A_%a.log")) +
                     "#SBATCH --array=" + array + "\n\nchunks=(\n";
  for (size_t k = 0; k < batch.chunks.size(); ++k)
    text += "  " + shellQuoted(frameListText(batch.chunks[k])) + "  # task " + std::to_string(k) + "\n";
  text += ")\n";
  std::vector<std::string> command = {twopass.string(), "render", options.scene.string()};
  command.insert(command.end(), options.taskRenderArgs.begin(), options.taskRenderArgs.end());
  if (batch.hasPassOne) command.insert(command.end(), {"--pass1", batch.solution.string()});
  text += "exec" + quotedWords(command) + " --frames \"${chunks[$SLURM_ARRAY_TASK_ID]}\"" + threadsArgument(options) +
          "\n";
  return text;
}

}  // namespace

std::vector<std::vector<int64_t>> frameChunks(const std::vector<int64_t>& frames, size_t chunk) {
  std::vector<std::vector<int64_t>> chunks;
  for (size_t k = 0; k < frames.size(); k += chunk)
    chunks.emplace_back(frames.begin() + std::ptrdiff_t(k), frames.begin() + std::ptrdiff_t(std::min(frames.size(), k + chunk)));
  return chunks;
}

std::string shellQuoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string shellWord(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789-_=./:%,+@") == std::string::npos;
  return plain ? text : shellQuoted(text);
}

SlurmBatch makeSlurmBatch(const FarmOptions& options, const fs::path& twopass, const std::string& commandLine) {
  const std::string name = batchName(options.scene);
  SlurmBatch batch;
  batch.logs = options.shared / "logs";
  batch.chunks = frameChunks(options.frames, options.chunk);
  batch.hasPassOne = farmComputesPassOne(options);
  if (batch.hasPassOne) {
    // What the solution depends on: not the thread count (pass 1 is deterministic across
    // them) nor --quiet.
    std::vector<std::string> identity = {options.scene.string()};
    for (size_t k = 0; k < options.passOneArgs.size(); ++k) {
      const std::string& word = options.passOneArgs[k];
      if (word == "--threads") ++k;
      else if (word != "--quiet" && word != "-q") identity.push_back(word);
    }
    batch.solution = options.shared / (name + ".pass1-" + hashHex(identity) + ".tp1");
    batch.passOne = {options.shared / (name + ".pass1.sbatch"), passOneText(options, batch, twopass, commandLine, name)};
  } else {
    batch.solution = options.render.pass1File;
  }
  batch.frames = {options.shared / (name + ".frames.sbatch"), framesText(options, batch, twopass, commandLine, name)};
  return batch;
}

}  // namespace twopass::cli
