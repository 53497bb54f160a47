#include "cli/farm_options.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <functional>
#include <regex>

#include "cli/render_frames.h"
#include "core/error.h"
#include "image/image_output.h"

namespace twopass::cli {
namespace {

namespace fs = std::filesystem;

struct FarmSpec {
  std::string name;
  std::string valueName;  // empty: a switch
  std::string help;
  std::function<void(FarmOptions&, const std::string& value)> set;
};

int parseCount(const std::string& flag, const std::string& text, int maximum) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < 1 || value > maximum)
    throw InputError("option " + flag + ": expected a whole number from 1 to " + std::to_string(maximum) + ", got '" +
                     text + "'");
  return value;
}

// Slurm's time formats: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, or unlimited.
void checkTimeLimit(const std::string& text) {
  static const std::regex format(R"(\d+(:\d+){0,2}|\d+-\d+(:\d+){0,2}|INFINITE|UNLIMITED|infinite|unlimited)");
  if (!std::regex_match(text, format))
    throw InputError("option --time-limit: expected minutes, HH:MM:SS or D-HH:MM:SS (Slurm's formats), got '" + text +
                     "'");
}

// What the farm sets itself: an --sbatch-arg of these would break the batch's chain.
void checkSbatchArg(const std::string& arg) {
  if (arg.size() < 2 || arg[0] != '-' || arg.find_first_of("\n\r") != std::string::npos)
    throw InputError("option --sbatch-arg: expected one sbatch option such as --mem=4G or --account=NAME, got '" +
                     arg + "'");
  const bool isLong = arg[1] == '-';
  const std::string name = isLong ? arg.substr(2, arg.find('=') - 2) : std::string(1, arg[1]);
  static const std::vector<std::string> reserved = {"array", "dependency", "output", "error", "job-name", "parsable",
                                                    "wrap", "a", "d", "o", "e", "J"};
  if (std::ranges::count(reserved, name) > 0)
    throw InputError("option --sbatch-arg: '" + arg + "' is set by twopass farm itself (array, dependency, " +
                     "output, job name)");
}

void checkName(const std::string& flag, const std::string& text) {
  if (text.empty() || text.find_first_of(" \t\n\r'\"\\") != std::string::npos)
    throw InputError("option " + flag + ": expected a name without spaces or quotes, got '" + text + "'");
}

const std::vector<FarmSpec>& farmSpecs() {
  static const std::vector<FarmSpec> specs = {
      {"--frames", "LIST", "frames of the camera animation, as render --frames (1-240, 1,5,9, 1-240x2)",
       [](FarmOptions& o, const std::string& v) { o.frames = parseFrameList(v); }},
      {"--chunk", "N", "frames per array task (default 1), in the order of --frames",
       [](FarmOptions& o, const std::string& v) { o.chunk = size_t(parseCount("--chunk", v, int(kMaxFrames))); }},
      {"--shared", "DIR", "folder every node reads and writes: the sbatch scripts, logs/ and the pass-1 solution "
                          "(default: farm/ in the folder of the first -o)",
       [](FarmOptions& o, const std::string& v) { o.shared = v; }},
      {"--partition", "NAME", "sbatch --partition",
       [](FarmOptions& o, const std::string& v) { checkName("--partition", v), o.partition = v; }},
      {"--time-limit", "T", "sbatch --time of each job and task (minutes, HH:MM:SS or D-HH:MM:SS)",
       [](FarmOptions& o, const std::string& v) { checkTimeLimit(v), o.timeLimit = v; }},
      {"--cpus-per-task", "C", "sbatch --cpus-per-task; each task renders with as many threads",
       [](FarmOptions& o, const std::string& v) { o.cpusPerTask = parseCount("--cpus-per-task", v, 4096); }},
      {"--max-running", "K", "array tasks running at once (sbatch --array=...%K)",
       [](FarmOptions& o, const std::string& v) { o.maxRunning = parseCount("--max-running", v, 1000000); }},
      {"--sbatch-arg", "ARG", "one more sbatch option for both jobs, e.g. --sbatch-arg=--mem=4G; repeatable (every farm "
                              "option may be written --name=VALUE)",
       [](FarmOptions& o, const std::string& v) { checkSbatchArg(v), o.sbatchArgs.push_back(v); }},
      {"--dry-run", "", "write the scripts and print the sbatch commands, submit nothing",
       [](FarmOptions& o, const std::string&) { o.dryRun = true; }},
  };
  return specs;
}

const OptionSpec<RenderOptions>* findRenderSpec(const std::string& flag) {
  for (const auto& spec : renderOptionTable())
    if (std::ranges::count(spec.names, flag) > 0) return &spec;
  return nullptr;
}

// Options whose value is a path: absolute in the scripts, which run in another folder.
bool takesPath(const OptionSpec<RenderOptions>& spec) {
  return spec.kind == ValueKind::Path || spec.names[0] == "-o";
}

// Where each render option goes: pass 1 only (it tunes the pass 1 that is computed), both,
// or the render tasks only.
enum class Destination { PassOne, Both, Render };
Destination destinationOf(const OptionSpec<RenderOptions>& spec) {
  if (spec.tunesComputedPass1) return Destination::PassOne;
  static const std::vector<std::string> both = {"--seed", "--threads", "--allow-external-files", "--quiet"};
  return std::ranges::count(both, spec.names[0]) > 0 ? Destination::Both : Destination::Render;
}

using GivenOptions = std::vector<std::pair<const OptionSpec<RenderOptions>*, std::vector<std::string>>>;

// Each render option given (its words) into the pass-1 job's options, the tasks', or both.
void routeRenderOptions(const GivenOptions& given, FarmOptions& options) {
  for (const auto& [spec, words] : given) {
    const Destination destination = destinationOf(*spec);
    if (destination != Destination::Render)
      options.passOneArgs.insert(options.passOneArgs.end(), words.begin(), words.end());
    if (destination != Destination::PassOne)
      options.taskRenderArgs.insert(options.taskRenderArgs.end(), words.begin(), words.end());
  }
}

}  // namespace

FarmOptions parseFarmOptions(const std::vector<std::string>& args) {
  if (args.empty() || args[0] != "slurm")
    throw InputError("twopass farm: expected the scheduler first (" +
                     std::string(args.empty() ? "none given" : "got '" + args[0] + "'") +
                     "; slurm is the one supported): " + farmUsage());
  FarmOptions options;
  bool framesGiven = false;
  GivenOptions given;  // the render options, in order
  for (size_t k = 1; k < args.size(); ++k) {
    const std::string& arg = args[k];
    // A farm option's value may also follow an '=' (--sbatch-arg=--mem=8G reads as sbatch's own do).
    const size_t equals = arg.rfind("--", 0) == 0 ? arg.find('=') : std::string::npos;
    const std::string flag = arg.substr(0, equals);
    const auto farm = std::ranges::find_if(farmSpecs(), [&](const FarmSpec& s) {
      return s.name == flag && (equals == std::string::npos || !s.valueName.empty());
    });
    const OptionSpec<RenderOptions>* render = farm == farmSpecs().end() ? findRenderSpec(arg) : nullptr;
    const bool takesValue = farm != farmSpecs().end() ? !farm->valueName.empty()
                                                      : render && render->kind != ValueKind::Switch;
    const bool valueFollows = takesValue && (farm == farmSpecs().end() || equals == std::string::npos);
    if (valueFollows && k + 1 == args.size()) throw InputError("option " + arg + " needs a value");
    if (farm != farmSpecs().end()) {
      farm->set(options, !takesValue ? "" : valueFollows ? args[++k] : arg.substr(equals + 1));
      framesGiven = framesGiven || flag == "--frames";
    } else if (render) {
      std::vector<std::string> words = {arg};
      if (takesValue) words.push_back(takesPath(*render) ? fs::absolute(args[++k]).string() : args[++k]);
      given.emplace_back(render, words);
    } else if (!arg.empty() && arg[0] == '-') {
      throw InputError("twopass farm: unknown option '" + arg + "' (see twopass --help)");
    } else if (!options.scene.empty()) {
      throw InputError("twopass farm: more than one scene given ('" + options.scene.string() + "' and '" + arg + "')");
    } else {
      options.scene = fs::absolute(arg);
    }
  }
  if (options.scene.empty()) throw InputError("twopass farm: no scene given: " + farmUsage());
  if (!framesGiven) throw InputError("twopass farm: no --frames given (e.g. --frames 1-240): " + farmUsage());

  const std::string framesText = frameListText(options.frames);
  auto renderCommand = [&](const std::vector<std::string>& renderArgs, const std::vector<std::string>& extra) {
    std::vector<std::string> command = {options.scene.string()};
    command.insert(command.end(), renderArgs.begin(), renderArgs.end());
    command.insert(command.end(), {"--frames", framesText});
    command.insert(command.end(), extra.begin(), extra.end());
    return command;
  };
  auto joinedArgs = [&] {
    std::vector<std::string> all;
    for (const auto& [spec, words] : given) all.insert(all.end(), words.begin(), words.end());
    return all;
  };
  options.render = parseRenderOptions(renderCommand(joinedArgs(), {}));
  if (options.render.outputs.empty()) {
    const fs::path output = fs::absolute(options.scene.stem().string() + ".####.exr");
    given.emplace_back(findRenderSpec("-o"), std::vector<std::string>{"-o", output.string()});
    options.render.outputs.push_back(output);
  }
  // Each task renders a chunk: render's own check would not see the frames of the others.
  if (options.frames.size() > 1)
    for (const auto& output : options.render.outputs)
      if (!hasFramePlaceholder(output.string()))
        throw InputError("output '" + output.string() + "': " + std::to_string(options.frames.size()) +
                         " frames would all write it; put #### (the frame number, zero-padded) or " +
                         kFramePlaceholder + " in the file name");
  if (options.shared.empty()) options.shared = options.render.outputs.front().parent_path() / "farm";
  options.shared = fs::absolute(options.shared);

  routeRenderOptions(given, options);
  if (farmComputesPassOne(options)) {  // the two commands as the jobs run them
    parseRenderOptions(renderCommand(options.taskRenderArgs, {"--pass1", (options.shared / "pass1.tp1").string()}));
    std::vector<std::string> passOne = {options.scene.string()};
    passOne.insert(passOne.end(), options.passOneArgs.begin(), options.passOneArgs.end());
    passOne.insert(passOne.end(), {"-o", (options.shared / "pass1.tp1").string()});
    parsePassOneOptions(passOne);
  }
  return options;
}

bool farmComputesPassOne(const FarmOptions& options) {
  return (methodFromName(options.render.method) & kTwoPassMethods) && options.render.pass1File.empty();
}

void checkFarmFiles(const FarmOptions& options) {
  std::error_code error;
  if (!fs::is_regular_file(options.scene, error) || ::access(options.scene.c_str(), R_OK) != 0)
    throw InputError("scene '" + options.scene.string() + "' is not a readable file");
  if (!options.render.pass1File.empty() && !fs::is_regular_file(options.render.pass1File, error))
    throw InputError("option --pass1: '" + options.render.pass1File.string() + "' is not a file");
  for (const auto& output : options.render.outputs) {
    std::string example = expandFramePattern(output.string(), options.frames.front());
    for (size_t at = example.find(kCameraPlaceholder); at != std::string::npos; at = example.find(kCameraPlaceholder))
      example.replace(at, std::string(kCameraPlaceholder).size(), "camera");
    validateOutputPath(example);
  }
  fs::path existing = options.shared;
  while (!fs::exists(existing, error) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, error))
    throw InputError("option --shared: '" + existing.string() + "' is not a folder");
  if (::access(existing.c_str(), W_OK | X_OK) != 0)
    throw InputError("option --shared: folder '" + existing.string() + "' is not writable");
}

std::string farmUsage() {
  std::string text = "twopass farm slurm SCENE --frames LIST [--chunk N] [-o PATTERN] [render options]";
  for (const FarmSpec& spec : farmSpecs())
    if (spec.name != "--frames" && spec.name != "--chunk")
      text += " [" + spec.name + (spec.valueName.empty() ? "" : " " + spec.valueName) + "]";
  return text;
}

std::vector<std::pair<std::string, std::string>> farmOptionHelp() {
  std::vector<std::pair<std::string, std::string>> entries;
  for (const FarmSpec& spec : farmSpecs())
    entries.emplace_back(spec.name + (spec.valueName.empty() ? "" : " " + spec.valueName), spec.help);
  return entries;
}

}  // namespace twopass::cli
