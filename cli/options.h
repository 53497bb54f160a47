// Command-line parsing for `twopass`: strict (every value checked, unknown flags rejected)
// so absurd options fail with exit code 1 before any work starts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace twopass::cli {

// Options of pass 1 shared by `twopass pass1` and the two-pass render methods.
struct Pass1Options {
  std::optional<uint64_t> particles;  // default: the solver's, unless --time is given
  std::optional<float> eps;
  std::optional<float> minAreaFraction;
};

struct RenderOptions {
  std::filesystem::path scene;  // empty -> the default scene shipped in the repository
  std::string method = "final";  // final, guided, firstpass or path
  std::vector<std::string> cameras;  // names, indices or "all", in order; empty -> the first camera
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
  std::optional<float> shortRayFactor;  // final: gather rays shorter than this many element sizes continue
  std::optional<float> linkStandIn;     // final: solid angle (sr) below which link sources stand in
  std::optional<bool> causticStandIn;   // final: caustic links stand in at the first gathering point
  std::optional<bool> mirrorLight;      // final/guided: next-event estimation through planar mirrors
  std::optional<bool> glassLight;       // final/guided: next-event estimation through glass
  std::optional<bool> rouletteControl;  // final/guided: pass 1 as the roulette's control variate
  // final/guided under --time: pass 1's share of the budget (unset: the method's default).
  std::optional<double> pass1TimeShare;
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

// Parsers throw InputError with a message naming the offending option.
RenderOptions parseRenderOptions(const std::vector<std::string>& args);
PassOneCommandOptions parsePassOneOptions(const std::vector<std::string>& args);
InfoOptions parseInfoOptions(const std::vector<std::string>& args);
CompareOptions parseCompareOptions(const std::vector<std::string>& args);

// Checks that a W x H image fits: at most 65536 a side, and its buffers within the
// machine's physical memory.
void checkResolution(int width, int height);

std::string usage();

}  // namespace twopass::cli
