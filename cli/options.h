// Command-line parsing for `twopass`: strict (every value checked, unknown flags rejected)
// so absurd options fail with exit code 1 before any work starts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/render_methods.h"

namespace twopass::cli {

// Options of pass 1 shared by `twopass pass1` and the two-pass render methods.
struct Pass1Options {
  std::optional<uint64_t> particles;  // default: the solver's, unless --time is given
  std::optional<float> eps;
  std::optional<float> minAreaFraction;
  std::optional<uint64_t> memoryLimitBytes;
};

struct RenderOptions {
  std::filesystem::path scene;  // empty -> the default scene shipped in the repository
  std::string method = "final";  // final, guided, firstpass or path
  std::vector<std::string> cameras;  // names, indices or "all", in order; empty -> the first camera
  // --frames: frames of the camera animation, in order (cli/render_frames.h); unset: a still.
  std::optional<std::vector<int64_t>> frames;
  double fps = 24;         // frame f shows the animation at f / fps seconds
  bool overwrite = false;  // --frames: render frames whose outputs exist again
  std::optional<int> samplesPerPixel;
  double timeBudgetSeconds = 0;  // 0 = no wall-clock limit
  int threads = 0;               // 0 = all cores
  int width = 0, height = 0;     // 0 = from the camera's aspect ratio
  uint64_t seed = 1;
  int maxDepth = 64;
  std::vector<std::filesystem::path> outputs;
  std::string view;
  float exposureStops = 0;
  std::filesystem::path ocioConfig;
  bool allowExternalFiles = false;
  bool quiet = false;
  // Two-pass methods.
  Pass1Options pass1;
  std::filesystem::path pass1File;  // load this solution instead of computing pass 1
  bool smoothShading = true;        // firstpass and final's gather reads: --shading smooth|flat
  int previewEvery = 0;             // firstpass: write the image every K pass-1 iterations
  std::optional<float> alpha;           // final/guided: BSDF share of the gather mixture
  std::optional<int> mediumPoints;     // gathering points per camera segment in a scattering medium
  std::optional<float> shortRayFactor;  // final: gather rays shorter than this many element sizes continue
  std::optional<float> linkStandIn;     // final: solid angle (sr) below which link sources stand in
  std::optional<bool> causticStandIn;   // final: caustic links stand in at the first gathering point
  std::optional<bool> adaptiveShare;    // final/guided: the gather's BSDF share per point from its links
  std::optional<bool> mirrorLight;      // final/guided: next-event estimation through planar mirrors
  std::optional<bool> glassLight;       // final/guided: next-event estimation through glass
  std::optional<bool> rouletteControl;  // final/guided: pass 1 as the roulette's control variate
  // final/guided under --time: pass 1's share of the budget (unset: the method's default).
  std::optional<double> pass1TimeShare;
  // radiosity (its shading is --shading too).
  std::optional<float> elementSize;       // metres
  std::optional<double> unshotFraction;   // stop at this unshot fraction of the emitted power
  bool ambient = true;                    // the ambient term in the image
  // photonmap: unset takes PhotonMapSettings' and PhotonMapImageSettings' defaults.
  std::optional<uint64_t> photons, causticPhotons;
  std::optional<int> neighbours;
  std::optional<float> maxRadius;         // metres
  std::optional<size_t> photonFilter;     // index into {cone, epanechnikov}
  std::optional<int> gatherRays;
};

// `twopass pass1 SCENE -o FILE`: compute and save the view-independent solution.
struct PassOneCommandOptions {
  std::filesystem::path scene;
  std::filesystem::path output;
  Pass1Options pass1;
  double timeBudgetSeconds = 0;
  int threads = 0;
  uint64_t seed = 1;
  bool allowExternalFiles = false;
  bool quiet = false;
};

struct InfoOptions {
  std::filesystem::path scene;
  bool allowExternalFiles = false;
};

struct CompareOptions {
  std::filesystem::path image;
  std::filesystem::path reference;
  bool json = false;
};

// `twopass report IMAGE... [--reference FILE] [--frames LIST] -o PAGE.html`.
struct ReportOptions {
  std::vector<std::filesystem::path> images;  // with --frames: patterns (cli/render_frames.h)
  std::filesystem::path reference;            // empty: none; with --frames a pattern or one still
  std::optional<std::vector<int64_t>> frames;
  std::filesystem::path output;
  std::string title;  // empty: the scene and camera of the first image
  std::string view;
  std::filesystem::path ocioConfig;
};

// Parsers throw InputError with a message naming the offending option.
RenderOptions parseRenderOptions(const std::vector<std::string>& args);
PassOneCommandOptions parsePassOneOptions(const std::vector<std::string>& args);
InfoOptions parseInfoOptions(const std::vector<std::string>& args);
CompareOptions parseCompareOptions(const std::vector<std::string>& args);
ReportOptions parseReportOptions(const std::vector<std::string>& args);

// Checks that a W x H image fits: at most 65536 a side, and its buffers within the
// machine's physical memory.
void checkResolution(int width, int height);

std::string usage();

// The option tables: each option's names, value kind, range, default, methods and help are
// written once, there; the parsers above, their checks and usage() are made from them.

// The option families of render/render_methods.h: an option applies to the methods that
// read its family (the method table says which).
using MethodSet = uint8_t;
inline constexpr MethodSet kMethodFinal = kFinalGatherOptions, kMethodFirstPass = kPreviewOptions;
inline constexpr MethodSet kGatherMethods = kGatherOptions;
inline constexpr MethodSet kTwoPassMethods = kPass1Options;
inline constexpr MethodSet kAllMethods = kCommonOptions;
inline constexpr MethodSet kRadiosityMethods = kRadiosityOptions;
inline constexpr MethodSet kPhotonMapMethods = kPhotonMapOptions;
MethodSet methodFromName(const std::string& name);  // the families it reads; 0 for no method

// Without --resolution the image is this wide, its height from the camera's aspect ratio.
inline constexpr int kDefaultImageWidth = 640;

enum class ValueKind : uint8_t {
  Switch,      // no value
  Whole,       // a whole number in [whole.minimum, whole.maximum]
  Real,        // a finite number in [real.minimum, real.maximum]
  Float,       // as Real, stored in a float: the range is checked at float precision
  Choice,      // one of `choices`
  Text,        // any string
  Path,        // a file or folder
  List,        // a string; each use of the option adds one
  Resolution,  // WxH
};

// What a setter receives: the text, and the member that the option's kind fills.
struct OptionValue {
  std::string text;  // empty for a Switch
  uint64_t whole = 0;
  double real = 0;    // Real and Float
  size_t choice = 0;  // index into OptionSpec::choices; 0 for a Switch (a bool field reads true)
  int width = 0, height = 0;
};

struct WholeRange {
  uint64_t minimum = 0, maximum = 0;
};
struct RealRange {
  double minimum = 0, maximum = 0;
};

// Members without a default carry `{}`, so that GCC's -Wmissing-field-initializers accepts
// the tables' designated initializers leaving them out.
template <typename Options>
struct OptionSpec {
  std::vector<std::string> names{};  // the first is the one usage() and the method checks name
  ValueKind kind = ValueKind::Switch;
  std::string valueName{};  // in usage(): N, FILE...; Choice: the choices joined by '|' when empty
  WholeRange whole{};
  RealRange real{};
  std::vector<std::string> choices{};
  // Shown in usage() in place of "{default}" in `help`; empty: none to show.
  std::string defaultShown{};
  MethodSet methods = kAllMethods;  // render: the methods it applies to (else refused)
  bool tunesComputedPass1 = false;  // render: refused with --pass1, which loads a solution
  std::string needs{};    // another option (its first name) without which this one is refused
  std::string example{};  // Text: a valid value (for the table's tests)
  std::string help{};
  std::function<void(Options&, const OptionValue&)> set{};
};

template <typename Options>
using OptionTable = std::vector<OptionSpec<Options>>;

const OptionTable<RenderOptions>& renderOptionTable();
const OptionTable<PassOneCommandOptions>& passOneOptionTable();
const OptionTable<InfoOptions>& infoOptionTable();
const OptionTable<CompareOptions>& compareOptionTable();
const OptionTable<ReportOptions>& reportOptionTable();

}  // namespace twopass::cli
