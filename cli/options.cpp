#include "cli/options.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace twopass::cli {
namespace {

// Walks the argument list; values of flags are taken with next().
class ArgumentCursor {
 public:
  explicit ArgumentCursor(const std::vector<std::string>& args) : args_(args) {}
  bool done() const { return index_ >= args_.size(); }
  const std::string& take() { return args_[index_++]; }
  const std::string& value(const std::string& flag) {
    if (done()) throw InputError("option " + flag + " needs a value");
    return take();
  }

 private:
  const std::vector<std::string>& args_;
  size_t index_ = 0;
};

template <typename Integer>
Integer parseInteger(const std::string& flag, const std::string& text, Integer minimum, Integer maximum) {
  Integer value{};
  const char* end = text.data() + text.size();
  auto [ptr, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || ptr != end || value < minimum || value > maximum) {
    std::ostringstream message;
    message << "option " << flag << ": expected a whole number from " << minimum << " to " << maximum
            << ", got '" << text << "'";
    throw InputError(message.str());
  }
  return value;
}

double parseReal(const std::string& flag, const std::string& text, double minimum, double maximum) {
  double value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || ptr != end || !std::isfinite(value) || value < minimum || value > maximum) {
    std::ostringstream message;
    message << "option " << flag << ": expected a number from " << minimum << " to " << maximum << ", got '"
            << text << "'";
    throw InputError(message.str());
  }
  return value;
}

void parseResolution(const std::string& text, int& width, int& height) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos) throw InputError("option --resolution: expected WxH (e.g. 640x480), got '" + text + "'");
  width = parseInteger<int>("--resolution", text.substr(0, x), 1, 65536);
  height = parseInteger<int>("--resolution", text.substr(x + 1), 1, 65536);
  checkResolution(width, height);
}

[[noreturn]] void unknownOption(const std::string& command, const std::string& arg) {
  throw InputError("twopass " + command + ": unknown option '" + arg + "' (see twopass --help)");
}

}  // namespace

void checkResolution(int width, int height) {
  if (width < 1 || height < 1 || width > 65536 || height > 65536)
    throw InputError("resolution " + std::to_string(width) + "x" + std::to_string(height) +
                     " is out of range (1 to 65536 a side)");
  // Accumulation buffers, output layers and one encoded copy: ~160 bytes a pixel.
  constexpr double kBytesPerPixel = 160;
  const double needed = double(width) * double(height) * kBytesPerPixel;
  const double physical = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (needed > 0.75 * physical) {
    std::ostringstream message;
    message << "resolution " << width << "x" << height << " needs about " << std::lround(needed / 1e9)
            << " GB of image buffers, more than this machine's " << std::lround(physical / 1e9) << " GB allow";
    throw InputError(message.str());
  }
}

RenderOptions parseRenderOptions(const std::vector<std::string>& args) {
  RenderOptions options;
  ArgumentCursor cursor(args);
  while (!cursor.done()) {
    const std::string arg = cursor.take();
    if (arg == "--method") {
      options.method = cursor.value(arg);
      if (options.method != "path")
        throw InputError("option --method: unknown method '" + options.method + "' (available: path)");
    } else if (arg == "--camera") {
      options.camera = cursor.value(arg);
    } else if (arg == "--spp") {
      options.samplesPerPixel = parseInteger<int>(arg, cursor.value(arg), 1, 1 << 24);
    } else if (arg == "--time") {
      options.timeBudgetSeconds = parseReal(arg, cursor.value(arg), 1e-3, 1e7);
    } else if (arg == "--threads") {
      options.threads = parseInteger<int>(arg, cursor.value(arg), 1, 4096);
    } else if (arg == "--resolution") {
      parseResolution(cursor.value(arg), options.width, options.height);
    } else if (arg == "--seed") {
      options.seed = parseInteger<uint64_t>(arg, cursor.value(arg), 0, UINT64_MAX);
    } else if (arg == "--max-depth") {
      options.maxDepth = parseInteger<int>(arg, cursor.value(arg), 1, 100000);
    } else if (arg == "-o" || arg == "--output") {
      options.outputs.emplace_back(cursor.value(arg));
    } else if (arg == "--view") {
      options.view = cursor.value(arg);
    } else if (arg == "--exposure") {
      options.exposureStops = float(parseReal(arg, cursor.value(arg), -64, 64));
    } else if (arg == "--ocio-config") {
      options.ocioConfig = cursor.value(arg);
    } else if (arg == "--allow-external-files") {
      options.allowExternalFiles = true;
    } else if (arg == "--quiet" || arg == "-q") {
      options.quiet = true;
    } else if (!arg.empty() && arg[0] == '-') {
      unknownOption("render", arg);
    } else if (options.scene.empty()) {
      options.scene = arg;
    } else {
      throw InputError("twopass render: more than one scene given ('" + options.scene.string() + "' and '" + arg + "')");
    }
  }
  return options;
}

InfoOptions parseInfoOptions(const std::vector<std::string>& args) {
  InfoOptions options;
  ArgumentCursor cursor(args);
  while (!cursor.done()) {
    const std::string arg = cursor.take();
    if (arg == "--allow-external-files") {
      options.allowExternalFiles = true;
    } else if (!arg.empty() && arg[0] == '-') {
      unknownOption("info", arg);
    } else if (options.scene.empty()) {
      options.scene = arg;
    } else {
      throw InputError("twopass info: more than one scene given");
    }
  }
  if (options.scene.empty()) throw InputError("twopass info: no scene given (usage: twopass info SCENE)");
  return options;
}

CompareOptions parseCompareOptions(const std::vector<std::string>& args) {
  CompareOptions options;
  std::vector<std::string> positional;
  for (const std::string& arg : args) {
    if (arg == "--json") {
      options.json = true;
    } else if (!arg.empty() && arg[0] == '-') {
      unknownOption("compare", arg);
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2)
    throw InputError("twopass compare: expected IMAGE and REFERENCE (usage: twopass compare IMAGE REFERENCE [--json])");
  options.image = positional[0];
  options.reference = positional[1];
  return options;
}

std::string usage() {
  return R"(usage: twopass COMMAND [options]

commands:
  render [SCENE]              render a glTF scene (default: the Cornell box in scenes/)
  info SCENE                  triangles, materials, lights, cameras, bounds and warnings
  compare IMAGE REFERENCE     RMSE, relative MSE, mean relative bias, worst pixel [--json]

render options:
  --method path               rendering method (the reference path tracer)
  --camera NAME|INDEX         camera of the file (default: the first; none: frame the scene)
  --spp N                     samples per pixel (default 64, or unlimited under --time)
  --time SECONDS              wall-clock budget for the whole render
  --threads N                 worker threads (default: all cores)
  --resolution WxH            image size (default: 640 wide, height from the camera aspect)
  --seed N                    random seed (default 1)
  --max-depth N               maximum path length (default 64)
  -o PATH                     output image, .exr (linear, with layers) or .png; repeatable
  --view NAME                 OCIO view for PNG output (default: the config's default view)
  --exposure STOPS            exposure applied before the view transform
  --ocio-config PATH          OCIO config (default: $OCIO, else the shipped config)
  --allow-external-files      let buffer and image URIs leave the scene's folder
  --quiet                     no progress output

exit codes: 0 success, 1 bad input, 2 system error, 3 interrupted
)";
}

}  // namespace twopass::cli
