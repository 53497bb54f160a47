#include "cli/options.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>
#include <type_traits>

#include "cli/farm_options.h"
#include "cli/option_parsing.h"
#include "cli/render_frames.h"
#include "core/error.h"
#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/memory_budget.h"
#include "pass1_solution/pass1_settings.h"
#include "pass2_gather/pass2_settings.h"
#include "path_tracer/path_tracer_settings.h"
// RadiositySettings comes through render/render_methods.h: cli/ may not include radiosity/.
#include "render/two_pass_budget.h"

namespace twopass::cli {
namespace {

using namespace option_parsing;

// "final (pass 1 + final gather), ... or path (...)", from the method table.
std::string methodDescriptions() {
  std::vector<std::string> items;
  for (const RenderMethod& method : renderMethods())
    items.push_back(std::string(method.name) + " (" + std::string(method.description) + ")");
  return joined(items, ", ", " or ");
}

// The methods (in the method table's order) that read any of `families`.
std::vector<std::string> methodNames(MethodSet families) {
  std::vector<std::string> names;
  for (const RenderMethod& method : renderMethods())
    if (method.options & families) names.emplace_back(method.name);
  return names;
}

// Options of `render` and `pass1` (and `info`: external files), the same for each.
template <typename Options>
OptionSpec<Options> externalFilesOption() {
  return {.names = {"--allow-external-files"}, .help = "let buffer and image URIs leave the scene's folder",
          .set = assign(&Options::allowExternalFiles)};
}
template <typename Options>
struct RunOptions {
  OptionSpec<Options> time, threads, seed, externalFiles, quiet;
};
template <typename Options>
RunOptions<Options> runOptions() {
  return {
      .time = {.names = {"--time"}, .kind = ValueKind::Real, .valueName = "SECONDS", .real = {1e-3, 1e7},
               .help = "wall-clock budget for the whole render (of each frame, with several cameras; the first "
                       "frame's covers pass 1, which the others reuse)",
               .set = assign(&Options::timeBudgetSeconds)},
      .threads = {.names = {"--threads"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {1, 4096},
                  .help = "worker threads (default: all cores)", .set = assign(&Options::threads)},
      .seed = {.names = {"--seed"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {0, UINT64_MAX},
               .defaultShown = std::to_string(Options{}.seed), .help = "random seed (default {default})",
               .set = assign(&Options::seed)},
      .externalFiles = externalFilesOption<Options>(),
      .quiet = {.names = {"--quiet", "-q"}, .help = "no progress output", .set = assign(&Options::quiet)},
  };
}

// What pass 1 computes: `twopass pass1`, and render's two-pass methods unless --pass1 loads it.
template <typename Options>
OptionTable<Options> passOneTuningOptions() {
  const Pass1Settings defaults;
  return {
      {.names = {"--particles"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {1000, uint64_t(1) << 40},
       .defaultShown = formatWhole(defaults.particles), .methods = kTwoPassMethods, .tunesComputedPass1 = true,
       .help = "pass-1 particle budget (default {default} unless --time is given)",
       .set = [](Options& o, const OptionValue& v) { store(o.pass1.particles, v); }},
      {.names = {"--eps"}, .kind = ValueKind::Float, .valueName = "E", .real = {1e-9, 1},
       .defaultShown = formatNumber(defaults.eps), .methods = kTwoPassMethods, .tunesComputedPass1 = true,
       .help = "refinement oracle threshold (default {default}; 1e-4 pays in long renders)",
       .set = [](Options& o, const OptionValue& v) { store(o.pass1.eps, v); }},
      {.names = {"--min-area"}, .kind = ValueKind::Float, .valueName = "F", .real = {1e-12, 1},
       .defaultShown = formatNumber(defaults.minAreaFraction), .methods = kTwoPassMethods,
       .tunesComputedPass1 = true, .help = "smallest element, as a fraction of the total area (default {default})",
       .set = [](Options& o, const OptionValue& v) { store(o.pass1.minAreaFraction, v); }},
      {.names = {"--memory-limit"}, .kind = ValueKind::Text, .valueName = "SIZE",
       .defaultShown = std::to_string(defaultPass1MemoryLimit() >> 20) + "M", .methods = kTwoPassMethods,
       .tunesComputedPass1 = true, .example = "2G",
       .help = "memory pass 1 may use, e.g. 512M or 2G; near it pass 1 stops refining and caps links, and says so "
               "(default {default}: half of this machine's memory or cgroup limit)",
       .set = [](Options& o, const OptionValue& v) { o.pass1.memoryLimitBytes = parseMemorySize("--memory-limit", v.text); }},
  };
}

using RenderSpec = OptionSpec<RenderOptions>;

RenderSpec onOffOption(const char* name, bool byDefault, MethodSet methods, std::optional<bool> RenderOptions::*field,
                       const char* help) {
  return {.names = {name}, .kind = ValueKind::Choice, .choices = {"on", "off"},
          .defaultShown = byDefault ? "on" : "off", .methods = methods, .help = help, .set = assign(field)};
}

OptionTable<RenderOptions> makeRenderTable() {
  using R = RenderOptions;
  const RunOptions<R> run = runOptions<R>();
  const Pass2Settings gather;
  const std::string sppDefaults = "path " + std::to_string(PathTracerSettings{}.samplesPerPixel) + ", final/guided " +
                                  std::to_string(gather.samplesPerPixel) + ", firstpass " +
                                  std::to_string(FirstPassImageSettings{}.samplesPerPixel);
  OptionTable<R> table = {
      {.names = {"--method"}, .kind = ValueKind::Choice, .valueName = "NAME", .choices = methodNames(kAllMethods),
       .defaultShown = R{}.method,
       .help = methodDescriptions() + "; default {default}",
       .set = assign(&R::method)},
      {.names = {"--camera"}, .kind = ValueKind::List, .valueName = "NAME|INDEX|all",
       .help = "camera of the file (default: the first; a file without one gets a camera framing the scene); "
               "repeatable, or all: every camera, rendered in one run that builds the scene, pass 1 and the "
               "gather tables once; then each -o path needs {camera}, which becomes the camera's name",
       .set = assign(&R::cameras)},
      {.names = {"--frames"}, .kind = ValueKind::Text, .valueName = "LIST", .example = "1-3",
       .help = "frames of the camera animation, e.g. 1-240, 1,5,9 or 1-240x2 (every 2nd), rendered in one run "
               "that computes pass 1 once; each -o path then needs #### (the frame number zero-padded to the "
               "count of #) or {frame}; a frame whose outputs exist is skipped, so running the command again "
               "resumes the batch",
       .set = [](R& o, const OptionValue& v) { o.frames = parseFrameList(v.text); }},
      {.names = {"--fps"}, .kind = ValueKind::Real, .valueName = "F", .real = {1e-3, 1e6},
       .defaultShown = formatNumber(R{}.fps), .needs = "--frames",
       .help = "with --frames: frames per second; frame f shows the animation at f / F seconds (default {default})",
       .set = assign(&R::fps)},
      {.names = {"--overwrite"}, .needs = "--frames",
       .help = "with --frames: render every frame again, also those whose outputs exist",
       .set = assign(&R::overwrite)},
      {.names = {"--spp"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {1, 1 << 24},
       .defaultShown = sppDefaults, .help = "samples per pixel (default: {default}; unlimited under --time)",
       .set = assign(&R::samplesPerPixel)},
      run.time,
      run.threads,
      {.names = {"--resolution"}, .kind = ValueKind::Resolution, .valueName = "WxH",
       .defaultShown = std::to_string(kDefaultImageWidth),
       .help = "image size (default: {default} wide, height from the camera aspect)",
       .set = [](R& o, const OptionValue& v) { o.width = v.width; o.height = v.height; }},
      run.seed,
      {.names = {"--max-depth"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {1, 100000},
       .defaultShown = std::to_string(R{}.maxDepth), .help = "maximum path length (default {default})",
       .set = assign(&R::maxDepth)},
      {.names = {"-o", "--output"}, .kind = ValueKind::List, .valueName = "PATH",
       .help = "output image, .exr (linear, with layers) or .png; repeatable", .set = assign(&R::outputs)},
      {.names = {"--view"}, .kind = ValueKind::Text, .valueName = "NAME",
       .help = "OCIO view for PNG output (default: the config's default view)", .set = assign(&R::view)},
      {.names = {"--exposure"}, .kind = ValueKind::Float, .valueName = "STOPS", .real = {-64, 64},
       .help = "exposure applied before the view transform", .set = assign(&R::exposureStops)},
      {.names = {"--ocio-config"}, .kind = ValueKind::Path, .valueName = "PATH",
       .help = "OCIO config (default: $OCIO, else the shipped config)", .set = assign(&R::ocioConfig)},
      run.externalFiles,
      run.quiet,
      // From here on the two-pass methods' options: usage() starts their section there.
      {.names = {"--pass1"}, .kind = ValueKind::Path, .valueName = "FILE", .methods = kTwoPassMethods,
       .help = "use a saved pass-1 solution instead of computing it (render only)", .set = assign(&R::pass1File)},
  };
  for (RenderSpec& spec : passOneTuningOptions<R>()) table.push_back(std::move(spec));
  table.insert(table.end(), {
      {.names = {"--shading"}, .kind = ValueKind::Choice, .choices = {"smooth", "flat"},
       .defaultShown = R{}.smoothShading ? "smooth" : "flat", .methods = kTwoPassMethods | kRadiosityMethods,
       .help = "first-pass image, and what final's gather rays read: corner interpolation or element values; "
               "radiosity: Gouraud or flat elements (default {default})",
       .set = assign(&R::smoothShading)},
      {.names = {"--preview-every"}, .kind = ValueKind::Whole, .valueName = "K", .whole = {1, 1000000},
       .methods = kMethodFirstPass, .tunesComputedPass1 = true,
       .help = "rewrite the outputs every K pass-1 iterations, showing pass 1 while it runs",
       .set = assign(&R::previewEvery)},
      {.names = {"--alpha"}, .kind = ValueKind::Float, .valueName = "A", .real = {Pass2Settings::kMinAlpha, 1},
       .defaultShown = formatNumber(gather.alpha), .methods = kGatherMethods,
       .help = "a fixed BSDF share of the gather mixture instead of the learned one, unless "
               "--adaptive-mixture on is given too (default {default} with --adaptive-mixture off)",
       .set = assign(&R::alpha)},
      {.names = {"--short-ray"}, .kind = ValueKind::Float, .valueName = "F", .real = {0, 1e6},
       .defaultShown = formatNumber(gather.shortRayFactor), .methods = kMethodFinal,
       .help = "gather rays shorter than F element sizes continue the path (default {default}; 4 pays in renders "
               "of thousands of samples per pixel)",
       .set = assign(&R::shortRayFactor)},
      {.names = {"--medium-points"}, .kind = ValueKind::Whole, .valueName = "N",
       .whole = {1, Pass2Settings::kMaxMediumPoints}, .defaultShown = std::to_string(gather.mediumPoints),
       .methods = kGatherMethods,
       .help = "gathering points on each camera-ray segment through a scattering medium, each with next-event "
               "estimation and a gather ray (default {default})",
       .set = assign(&R::mediumPoints)},
      onOffOption("--adaptive-mixture", gather.adaptiveShare, kGatherMethods, &R::adaptiveShare,
                  "each gathering point's BSDF share learned from a few gather samples before the render "
                  "instead of --alpha (default {default}, see pass2_gather/mixture_learning.h)"),
      onOffOption("--mirror-light", gather.mirrorLight, kGatherMethods, &R::mirrorLight,
                  "next-event estimation through the planar mirrors the links name (default {default}, see "
                  "pass2_gather/mirror_light.h)"),
      onOffOption("--glass-light", gather.glassLight, kGatherMethods, &R::glassLight,
                  "next-event estimation through glass, for light sample rays that glass blocks (default "
                  "{default}, see pass2_gather/glass_light.h)"),
      onOffOption("--roulette-cv", gather.rouletteControlVariate, kGatherMethods, &R::rouletteControl,
                  "pass 1 as the control variate of the pass-1 roulette (default {default}, see "
                  "pass2_gather/pass2_settings.h)"),
      {.names = {"--link-standin"}, .kind = ValueKind::Float, .valueName = "SR", .real = {0, 4 * std::numbers::pi},
       .defaultShown = formatNumber(gather.linkStandInSolidAngle), .methods = kMethodFinal,
       .help = "link sources smaller than SR steradians stand in for their light without gather rays (0: off; "
               "default {default}, see pass2_settings.h)",
       .set = assign(&R::linkStandIn)},
      onOffOption("--caustic-standin", gather.causticStandIn, kMethodFinal, &R::causticStandIn,
                  "at the first gathering point, light through curved glass and steel or several mirrors comes "
                  "from pass 1's caustic links instead of rare gather rays (default {default}, see "
                  "pass1_solution/specular_chain.h)"),
      {.names = {"--pass1-share"}, .kind = ValueKind::Real, .valueName = "S", .real = {0.01, 0.99},
       .defaultShown = "final " + formatNumber(TwoPassBudget::kFinalShare) + ", guided " +
                       formatNumber(TwoPassBudget::kGuidedShare),
       .methods = kGatherMethods, .help = "under --time, pass 1's share of the budget (default {default})",
       .set = assign(&R::pass1TimeShare)},
      // From here on the radiosity baseline's options: usage() starts their section there.
      {.names = {"--element-size"}, .kind = ValueKind::Float, .valueName = "METRES", .real = {1e-6, 1e6},
       .defaultShown = "the scene's bounding diagonal / " + formatNumber(RadiositySettings::kDiagonalsPerElement),
       .methods = kRadiosityMethods,
       .help = "longest element edge of the uniform mesh (default {default})", .set = assign(&R::elementSize)},
      {.names = {"--unshot"}, .kind = ValueKind::Real, .valueName = "F", .real = {1e-9, 0.999},
       .defaultShown = formatNumber(RadiositySettings{}.unshotFraction), .methods = kRadiosityMethods,
       .help = "stop shooting once the unshot power is at most F of the emitted power (default {default}; "
               "--time may stop it earlier)",
       .set = assign(&R::unshotFraction)},
      {.names = {"--ambient"}, .kind = ValueKind::Choice, .choices = {"on", "off"}, .defaultShown = "on",
       .methods = kRadiosityMethods,
       .help = "add Cohen et al.'s ambient term for the unshot light to the image (default {default})",
       .set = [](R& o, const OptionValue& v) { o.ambient = v.text == "on"; }},
      // From here on the photon-map baseline's options: usage() starts their section there.
      {.names = {"--photons"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {1, uint64_t(1) << 32},
       .defaultShown = formatWhole(PhotonMapSettings{}.globalPhotons), .methods = kPhotonMapMethods,
       .help = "photons stored in the global map (default {default}; under --time at most this many)",
       .set = assign(&R::photons)},
      {.names = {"--caustic-photons"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {0, uint64_t(1) << 32},
       .defaultShown = formatWhole(PhotonMapSettings{}.causticPhotons), .methods = kPhotonMapMethods,
       .help = "photons stored in the caustic map, emitted until it holds them or " +
               std::to_string(PhotonMapSettings::kCausticEmissionFactor) + " times as many left the lights "
               "(default {default})",
       .set = assign(&R::causticPhotons)},
      {.names = {"--neighbours"}, .kind = ValueKind::Whole, .valueName = "K", .whole = {1, 4096},
       .defaultShown = std::to_string(PhotonMapSettings{}.neighbours), .methods = kPhotonMapMethods,
       .help = "nearest photons per radiance estimate (default {default})", .set = assign(&R::neighbours)},
      {.names = {"--max-radius"}, .kind = ValueKind::Float, .valueName = "METRES", .real = {1e-6, 1e6},
       .defaultShown = "the scene's bounding diagonal / " + formatNumber(PhotonMapSettings::kDiagonalsPerRadius),
       .methods = kPhotonMapMethods, .help = "largest radius of a radiance estimate (default {default})",
       .set = assign(&R::maxRadius)},
      {.names = {"--photon-filter"}, .kind = ValueKind::Choice, .choices = {"cone", "epanechnikov"},
       .defaultShown = "cone", .methods = kPhotonMapMethods,
       .help = "kernel of the radiance estimate (default {default})",
       .set = [](R& o, const OptionValue& v) { o.photonFilter = v.choice; }},
      {.names = {"--gather-rays"}, .kind = ValueKind::Whole, .valueName = "N", .whole = {1, 4096},
       .defaultShown = "1", .methods = kPhotonMapMethods,
       .help = "final-gather rays per pixel sample into the global map (default {default})",
       .set = assign(&R::gatherRays)},
  });
  return table;
}

OptionTable<PassOneCommandOptions> makePassOneTable() {
  using Options = PassOneCommandOptions;
  const RunOptions<Options> run = runOptions<Options>();
  OptionTable<Options> table = {
      {.names = {"-o", "--output"}, .kind = ValueKind::Path, .valueName = "FILE", .help = "the solution file",
       .set = assign(&Options::output)},
      run.time, run.threads, run.seed, run.externalFiles, run.quiet,
  };
  for (auto& spec : passOneTuningOptions<Options>()) table.push_back(std::move(spec));
  return table;
}

// What a render option needs of the method and of --pass1, from the table.
void checkApplicability(const RenderOptions& options, const ParsedArguments<RenderOptions>& parsed) {
  const MethodSet method = methodFromName(options.method);
  const bool loadsPass1 =
      std::ranges::any_of(parsed.given, [](const RenderSpec* spec) { return spec->names[0] == "--pass1"; });
  for (const RenderSpec* spec : parsed.given) {
    const std::string& flag = spec->names[0];
    if (!(spec->methods & method))
      throw InputError("option " + flag + " needs --method " + joined(methodNames(spec->methods), ", ", " or ") +
                       ", not " + options.method);
    if (spec->tunesComputedPass1 && loadsPass1)
      throw InputError("option " + flag + " tunes the pass 1 that is computed: it does not apply with --pass1, "
                       "which loads a saved solution");
  }
}

// Options that need another (--fps and --overwrite need --frames); previews would put
// unfinished images where a resumed batch looks for finished frames.
void checkFrameOptions(const RenderOptions& options, const ParsedArguments<RenderOptions>& parsed) {
  for (const RenderSpec* spec : parsed.given) {
    const std::string& flag = spec->names[0];
    const bool needed = spec->needs.empty() || std::ranges::any_of(parsed.given, [&](const RenderSpec* other) {
      return other->names[0] == spec->needs;
    });
    if (!needed) throw InputError("option " + flag + " needs " + spec->needs);
    if (options.frames && flag == "--preview-every")
      throw InputError("option --preview-every does not apply with --frames: a preview in a frame's file would "
                       "pass for the finished frame when the batch resumes");
  }
}

// `usage()` lines: "  NAMES VALUE" padded to the help column, the help wrapped after it.
constexpr size_t kHelpColumn = 30, kLineWidth = 108;

void appendEntry(std::string& out, const std::string& head, const std::string& help) {
  std::string line = "  " + head;
  line.resize(std::max(line.size(), kHelpColumn - 1), ' ');  // each word comes with a space
  std::istringstream words(help);
  for (std::string word; words >> word; line += " " + word) {
    if (line.size() >= kHelpColumn && line.size() + 1 + word.size() > kLineWidth) {
      out += line + "\n";
      line = std::string(kHelpColumn - 1, ' ');
    }
  }
  out += line + "\n";
}

template <typename Options>
std::string helpWithDefault(const OptionSpec<Options>& spec) {
  std::string help = spec.help;
  const size_t at = help.find("{default}");
  return at == std::string::npos ? help : help.replace(at, 9, spec.defaultShown);
}

void appendRenderEntry(std::string& out, const RenderSpec& spec) {
  std::string head = joined(spec.names, ", ");
  if (spec.kind == ValueKind::Choice && spec.valueName.empty())
    head.append(" ").append(joined(spec.choices, "|"));
  else if (spec.kind != ValueKind::Switch)
    head.append(" ").append(spec.valueName);
  // Within the two-pass options, those of some methods only say which.
  const bool someMethods = spec.methods != kAllMethods && spec.methods != kTwoPassMethods;
  const std::string methods = someMethods ? joined(methodNames(spec.methods), "/") + ": " : "";
  appendEntry(out, head, methods + helpWithDefault(spec));
}

// `text` " [--a --b]": the options of a command that usage() does not describe one by one.
template <typename Options>
std::string withFlagList(std::string text, const OptionTable<Options>& table, const std::string& skip = "") {
  text += " [";
  for (const auto& spec : table)
    if (spec.names[0] != skip) text += spec.names[0] + " ";
  text.back() = ']';
  return text;
}

}  // namespace

MethodSet methodFromName(const std::string& name) {
  const RenderMethod* method = findRenderMethod(name);
  return method ? method->options : 0;
}

const OptionTable<RenderOptions>& renderOptionTable() {
  static const OptionTable<RenderOptions> table = makeRenderTable();
  return table;
}

const OptionTable<PassOneCommandOptions>& passOneOptionTable() {
  static const OptionTable<PassOneCommandOptions> table = makePassOneTable();
  return table;
}

const OptionTable<InfoOptions>& infoOptionTable() {
  static const OptionTable<InfoOptions> table = {externalFilesOption<InfoOptions>()};
  return table;
}

const OptionTable<CompareOptions>& compareOptionTable() {
  static const OptionTable<CompareOptions> table = {
      {.names = {"--json"}, .help = "print the measures as JSON", .set = assign(&CompareOptions::json)}};
  return table;
}

const OptionTable<ReportOptions>& reportOptionTable() {
  using P = ReportOptions;
  static const OptionTable<ReportOptions> table = {
      {.names = {"-o", "--output"}, .kind = ValueKind::Path, .valueName = "PAGE", .help = "the page, .html",
       .set = assign(&P::output)},
      {.names = {"--reference"}, .kind = ValueKind::Path, .valueName = "FILE",
       .help = "the image the others are measured against (relative MSE, bias, error panel)",
       .set = assign(&P::reference)},
      {.names = {"--frames"}, .kind = ValueKind::Text, .valueName = "LIST", .example = "1-3",
       .help = "the images are frame patterns (# or {frame}): a page for these frames, with a strip to pick one",
       .set = [](P& o, const OptionValue& v) { o.frames = parseFrameList(v.text); }},
      {.names = {"--title"}, .kind = ValueKind::Text, .valueName = "TEXT", .example = "kitchen",
       .help = "the page's title (default: the first image's scene and camera)", .set = assign(&P::title)},
      {.names = {"--view"}, .kind = ValueKind::Text, .valueName = "NAME",
       .help = "OCIO view the page shows (default: the config's default view)", .set = assign(&P::view)},
      {.names = {"--ocio-config"}, .kind = ValueKind::Path, .valueName = "PATH",
       .help = "OCIO config (default: $OCIO, else the shipped config)", .set = assign(&P::ocioConfig)}};
  return table;
}

void checkResolution(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
    throw InputError("resolution " + std::to_string(width) + "x" + std::to_string(height) + " is out of range (1 to " +
                     std::to_string(kMaxImageSide) + " a side)");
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
  const auto parsed = parseArguments("render", renderOptionTable(), args, options);
  if (parsed.positional.size() > 1)
    throw InputError("twopass render: more than one scene given ('" + parsed.positional[0] + "' and '" +
                     parsed.positional[1] + "')");
  if (!parsed.positional.empty()) options.scene = parsed.positional[0];
  checkApplicability(options, parsed);
  checkFrameOptions(options, parsed);
  return options;
}

PassOneCommandOptions parsePassOneOptions(const std::vector<std::string>& args) {
  PassOneCommandOptions options;
  const auto parsed = parseArguments("pass1", passOneOptionTable(), args, options);
  if (parsed.positional.size() > 1) throw InputError("twopass pass1: more than one scene given");
  if (parsed.positional.empty()) throw InputError("twopass pass1: no scene given (usage: twopass pass1 SCENE -o FILE)");
  options.scene = parsed.positional[0];
  if (options.output.empty()) throw InputError("twopass pass1: no output file given (-o FILE)");
  return options;
}

InfoOptions parseInfoOptions(const std::vector<std::string>& args) {
  InfoOptions options;
  const auto parsed = parseArguments("info", infoOptionTable(), args, options);
  if (parsed.positional.size() > 1) throw InputError("twopass info: more than one scene given");
  if (parsed.positional.empty()) throw InputError("twopass info: no scene given (usage: twopass info SCENE)");
  options.scene = parsed.positional[0];
  return options;
}

CompareOptions parseCompareOptions(const std::vector<std::string>& args) {
  CompareOptions options;
  const auto parsed = parseArguments("compare", compareOptionTable(), args, options);
  if (parsed.positional.size() != 2)
    throw InputError("twopass compare: expected IMAGE and REFERENCE (usage: " +
                     withFlagList("twopass compare IMAGE REFERENCE", compareOptionTable()) + ")");
  options.image = parsed.positional[0];
  options.reference = parsed.positional[1];
  return options;
}

ReportOptions parseReportOptions(const std::vector<std::string>& args) {
  ReportOptions options;
  const auto parsed = parseArguments("report", reportOptionTable(), args, options);
  const std::string shape = withFlagList("twopass report IMAGE... -o PAGE.html", reportOptionTable(), "-o");
  if (parsed.positional.empty()) throw InputError("twopass report: no image given (usage: " + shape + ")");
  if (options.output.empty()) throw InputError("twopass report: no output page given (-o PAGE.html)");
  for (const std::string& image : parsed.positional) options.images.emplace_back(image);
  return options;
}

std::string usage() {
  std::string out = "usage: twopass COMMAND [options]\n\ncommands:\n";
  appendEntry(out, "render [SCENE]", "render a glTF scene (default: scenes/kitchen/kitchen.gltf)");
  appendEntry(out, "pass1 SCENE -o FILE",
              withFlagList("compute pass 1 (radiosity) and save the view-independent solution", passOneOptionTable(),
                           "-o"));
  appendEntry(out, "info SCENE|SOLUTION",
              withFlagList("triangles, materials, lights, cameras, bounds and warnings; or the settings and outcome of "
                           "a pass-1 solution",
                           infoOptionTable()));
  appendEntry(out, "compare IMAGE REFERENCE",
              withFlagList("RMSE, relative MSE, mean relative bias, worst pixel", compareOptionTable()));
  appendEntry(out, "farm slurm SCENE --frames LIST",
              "submit a batch of frames to Slurm: pass 1 as one job, the frames as an array job after it");
  appendEntry(out, "report IMAGE... -o PAGE.html",
              withFlagList("one HTML page comparing EXR renders (first pass, final, ...): slider, exposure, error "
                           "against a reference, frames of a batch",
                           reportOptionTable(), "-o"));
  out += "\nrender options:\n";
  const auto& table = renderOptionTable();
  size_t k = 0;
  for (; k < table.size() && table[k].methods == kAllMethods; ++k) appendRenderEntry(out, table[k]);
  out += "\ntwo-pass options (render --method final|guided|firstpass, and pass1):\n";
  for (; k < table.size() && table[k].methods != kRadiosityMethods; ++k) appendRenderEntry(out, table[k]);
  out += "\nradiosity options (render --method radiosity; see cli/README.md):\n";
  for (; k < table.size() && table[k].methods != kPhotonMapMethods; ++k) appendRenderEntry(out, table[k]);
  out += "\nphoton map options (render --method photonmap; see cli/README.md):\n";
  for (; k < table.size(); ++k) appendRenderEntry(out, table[k]);
  out += "\nfarm options (every render option passes through to the frames; see cli/README.md):\n";
  for (const auto& [head, help] : farmOptionHelp()) appendEntry(out, head, help);
  out += "\nexit codes: 0 success, 1 bad input, 2 system error, 3 interrupted\n";
  return out;
}

}  // namespace twopass::cli
