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

// A two-way option value: true for `first`, false for `second`, an input error otherwise.
bool parseChoice(const std::string& flag, const std::string& text, const char* first, const char* second) {
  if (text != first && text != second)
    throw InputError("option " + flag + ": expected " + first + " or " + second + ", got '" + text + "'");
  return text == first;
}

void parseResolution(const std::string& text, int& width, int& height) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos) throw InputError("option --resolution: expected WxH (e.g. 640x480), got '" + text + "'");
  width = parseInteger<int>("--resolution", text.substr(0, x), 1, 65536);
  height = parseInteger<int>("--resolution", text.substr(x + 1), 1, 65536);
  checkResolution(width, height);
}

// Pass-1 flags shared by `render` and `pass1`; false when `arg` is not one of them.
bool parsePass1Flag(const std::string& arg, ArgumentCursor& cursor, Pass1Options& options) {
  if (arg == "--particles") {
    options.particles = parseInteger<uint64_t>(arg, cursor.value(arg), 1000, uint64_t(1) << 40);
  } else if (arg == "--eps") {
    options.eps = float(parseReal(arg, cursor.value(arg), 1e-9, 1.0));
  } else if (arg == "--min-area") {
    options.minAreaFraction = float(parseReal(arg, cursor.value(arg), 1e-12, 1.0));
  } else {
    return false;
  }
  return true;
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
      if (options.method != "path" && options.method != "firstpass" && options.method != "final" &&
          options.method != "guided")
        throw InputError("option --method: unknown method '" + options.method +
                         "' (available: final, guided, firstpass, path)");
    } else if (arg == "--camera") {
      options.cameras.push_back(cursor.value(arg));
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
    } else if (arg == "--pass1") {
      options.pass1File = cursor.value(arg);
    } else if (arg == "--shading") {
      options.smoothShading = parseChoice(arg, cursor.value(arg), "smooth", "flat");
    } else if (arg == "--preview-every") {
      options.previewEvery = parseInteger<int>(arg, cursor.value(arg), 1, 1000000);
    } else if (arg == "--alpha") {
      options.alpha = float(parseReal(arg, cursor.value(arg), 1e-3, 1.0));
    } else if (arg == "--link-standin") {
      options.linkStandIn = float(parseReal(arg, cursor.value(arg), 0.0, 4.0 * 3.14159265358979));
    } else if (arg == "--caustic-standin") {
      options.causticStandIn = parseChoice(arg, cursor.value(arg), "on", "off");
    } else if (arg == "--mirror-light") {
      options.mirrorLight = parseChoice(arg, cursor.value(arg), "on", "off");
    } else if (arg == "--glass-light") {
      options.glassLight = parseChoice(arg, cursor.value(arg), "on", "off");
    } else if (arg == "--roulette-cv") {
      options.rouletteControl = parseChoice(arg, cursor.value(arg), "on", "off");
    } else if (arg == "--short-ray") {
      options.shortRayFactor = float(parseReal(arg, cursor.value(arg), 0.0, 1e6));
    } else if (arg == "--pass1-share") {
      options.pass1TimeShare = parseReal(arg, cursor.value(arg), 0.01, 0.99);
    } else if (parsePass1Flag(arg, cursor, options.pass1)) {
    } else if (!arg.empty() && arg[0] == '-') {
      unknownOption("render", arg);
    } else if (options.scene.empty()) {
      options.scene = arg;
    } else {
      throw InputError("twopass render: more than one scene given ('" + options.scene.string() + "' and '" + arg + "')");
    }
  }
  const bool twoPass = options.method != "path";
  if (!twoPass && (!options.pass1File.empty() || options.previewEvery > 0 || options.pass1.particles ||
                   options.pass1.eps || options.pass1.minAreaFraction))
    throw InputError("options --pass1, --preview-every, --particles, --eps and --min-area need a two-pass method "
                     "(--method final, guided or firstpass)");
  if (options.previewEvery > 0 && options.method != "firstpass")
    throw InputError("option --preview-every shows pass 1 while it runs: it needs --method firstpass");
  if ((options.alpha || options.shortRayFactor || options.mirrorLight || options.glassLight ||
       options.rouletteControl) &&
      options.method != "final" && options.method != "guided")
    throw InputError(
        "options --alpha, --short-ray, --mirror-light, --glass-light and --roulette-cv need --method final or guided");
  if (options.linkStandIn && options.method != "final") throw InputError("option --link-standin needs --method final");
  if (options.causticStandIn && options.method != "final")
    throw InputError("option --caustic-standin needs --method final");
  if (!options.pass1File.empty() && (options.previewEvery > 0 || options.pass1.particles || options.pass1.eps ||
                                     options.pass1.minAreaFraction))
    throw InputError("option --pass1 loads a saved solution: --preview-every, --particles, --eps and --min-area "
                     "do not apply");
  return options;
}

PassOneCommandOptions parsePassOneOptions(const std::vector<std::string>& args) {
  PassOneCommandOptions options;
  ArgumentCursor cursor(args);
  while (!cursor.done()) {
    const std::string arg = cursor.take();
    if (arg == "-o" || arg == "--output") {
      options.output = cursor.value(arg);
    } else if (arg == "--time") {
      options.timeBudgetSeconds = parseReal(arg, cursor.value(arg), 1e-3, 1e7);
    } else if (arg == "--threads") {
      options.threads = parseInteger<int>(arg, cursor.value(arg), 1, 4096);
    } else if (arg == "--seed") {
      options.seed = parseInteger<uint64_t>(arg, cursor.value(arg), 0, UINT64_MAX);
    } else if (arg == "--allow-external-files") {
      options.allowExternalFiles = true;
    } else if (arg == "--quiet" || arg == "-q") {
      options.quiet = true;
    } else if (parsePass1Flag(arg, cursor, options.pass1)) {
    } else if (!arg.empty() && arg[0] == '-') {
      unknownOption("pass1", arg);
    } else if (options.scene.empty()) {
      options.scene = arg;
    } else {
      throw InputError("twopass pass1: more than one scene given");
    }
  }
  if (options.scene.empty()) throw InputError("twopass pass1: no scene given (usage: twopass pass1 SCENE -o FILE)");
  if (options.output.empty()) throw InputError("twopass pass1: no output file given (-o FILE)");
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
  render [SCENE]              render a glTF scene (default: scenes/kitchen/kitchen.gltf)
  pass1 SCENE -o FILE         compute pass 1 (radiosity) and save the view-independent solution
  info SCENE                  triangles, materials, lights, cameras, bounds and warnings
  compare IMAGE REFERENCE     RMSE, relative MSE, mean relative bias, worst pixel [--json]

render options:
  --method NAME               final (default: pass 1 + final gather), guided (unbiased, link-guided),
                              firstpass (pass 1 shown directly) or path (the reference path tracer)
  --camera NAME|INDEX|all     camera of the file (default: the first; a file without one gets a camera
                              framing the scene); repeatable, or all: every camera, rendered in one run
                              that builds the scene, pass 1 and the gather tables once; then each -o
                              path needs {camera}, which becomes the camera's name
  --spp N                     samples per pixel (default: path 64, final/guided 16, firstpass 16;
                              unlimited under --time)
  --time SECONDS              wall-clock budget for the whole render (of each frame, with several cameras;
                              the first frame's covers pass 1, which the others reuse)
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

two-pass options (render --method final|guided|firstpass, and pass1):
  --pass1 FILE                use a saved pass-1 solution instead of computing it (render only)
  --particles N               pass-1 particle budget (default 1,000,000 unless --time is given)
  --eps E                     refinement oracle threshold (default 5e-4; 1e-4 pays in long renders)
  --min-area F                smallest element, as a fraction of the total area (default 1e-6)
  --shading smooth|flat       first-pass image, and what final's gather rays read: corner interpolation
                              or element values (default smooth)
  --preview-every K           first-pass image: rewrite the outputs every K pass-1 iterations
  --alpha A                   final/guided: BSDF share of the gather mixture (default 0.7)
  --short-ray F               final: gather rays shorter than F element sizes continue the path (default 2;
                              4 pays in renders of thousands of samples per pixel)
  --mirror-light on|off       final/guided: next-event estimation through the planar mirrors the links name
                              (default on, see pass2_gather/mirror_light.h)
  --glass-light on|off        final/guided: next-event estimation through glass, for light sample rays that
                              glass blocks (default on, see pass2_gather/glass_light.h)
  --roulette-cv on|off        final/guided: pass 1 as the control variate of the pass-1 roulette (default on,
                              see pass2_gather/pass2_settings.h)
  --link-standin SR           final: link sources smaller than SR steradians stand in for their light
                              without gather rays (default 0: off, see pass2_settings.h)
  --caustic-standin on|off    final: at the first gathering point, light through curved glass and steel
                              or several mirrors comes from pass 1's caustic links instead of rare gather
                              rays (default on, see pass1_hmcr/specular_chain.h)
  --pass1-share S             final/guided under --time: pass 1's share of the budget (default final 0.25,
                              guided 0.1)

exit codes: 0 success, 1 bad input, 2 system error, 3 interrupted
)";
}

}  // namespace twopass::cli
