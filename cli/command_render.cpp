// `twopass render`: load, build the render-ready scene, run a method, write every output.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/render_frames.h"
#include "cli/render_setup.h"
#include "core/error.h"
#include "image/display_transform.h"
#include "image/image_output.h"
#include "pass1_hmcr/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_hmcr/solution_file.h"
#include "pass2_gather/gather_integrator.h"
#include "path_tracer/path_integrator.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass::cli {
namespace {

constexpr int kDefaultWidth = 640;
constexpr int kDefaultPathSamples = 64;
constexpr int kDefaultFirstPassSamples = FirstPassImageSettings{}.samplesPerPixel;
// --preview-every rewrites the image while pass 1 runs: cheap, edges may alias.
constexpr int kPreviewSamples = 4;
constexpr int kDefaultGatherSamples = 16;
std::filesystem::path defaultScene() {
  return std::filesystem::path(TWOPASS_SCENES_DIR) / "kitchen" / "kitchen.gltf";
}

// The camera's aspect ratio decides the height unless --resolution gave both.
void chooseResolution(const RenderOptions& options, const Camera& camera, int& width, int& height) {
  if (options.width > 0) {
    width = options.width;
    height = options.height;
    return;
  }
  const float aspect = camera.aspectRatio > 0 ? camera.aspectRatio : 4.0f / 3.0f;
  width = kDefaultWidth;
  height = std::max(1, int(std::lround(kDefaultWidth / aspect)));
}

// A bad view or OCIO config must fail before the render, not after it.
void validateDisplay(const DisplaySettings& display, const std::vector<std::filesystem::path>& outputs) {
  bool anyPng = !display.view.empty() || !display.ocioConfig.empty();
  for (const auto& output : outputs) {
    std::string ext = output.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    anyPng |= ext == ".png";
  }
  if (!anyPng) return;
  RenderedImage probe;
  probe.width = probe.height = 1;
  probe.layers.push_back({"", {"R", "G", "B", "A"}, {0.18f, 0.18f, 0.18f, 1.0f}});
  encodeForDisplay(probe, display);
}

// What the frames of one run share, made by the first frame that needs it: pass 1 (computed
// or loaded) and the gather tables. The solution stays in place once made: the tables point
// into it.
struct SharedPasses {
  std::optional<Pass1Solution> solution;
  std::optional<GatherMixture> tables;
  bool reused = false;  // the current frame found the solution made
};

struct RenderJob {
  const RenderOptions& options;
  const RenderScene& scene;
  const Camera& camera;
  int width = 0, height = 0;
  CancelToken& cancel;
  ProgressBar& progress;
  SharedPasses& shared;
};

struct MethodResult {
  RenderedImage image;
  std::string summary;
  bool interrupted = false;
};

MethodResult renderPath(const RenderJob& job) {
  PathTracerSettings settings;
  settings.width = job.width;
  settings.height = job.height;
  settings.timeBudgetSeconds = job.options.timeBudgetSeconds;
  // Under a time budget alone the sample count is open-ended.
  settings.samplesPerPixel =
      job.options.samplesPerPixel.value_or(job.options.timeBudgetSeconds > 0 ? 0 : kDefaultPathSamples);
  settings.maxDepth = job.options.maxDepth;
  settings.seed = job.options.seed;
  PathRenderResult result = renderPathTraced(job.scene, job.camera, settings, job.cancel, job.progress.callback());
  return {std::move(result.image),
          std::to_string(result.samplesPerPixel) + " spp in " + std::to_string(result.seconds) + " s",
          result.interrupted};
}

// The solution an earlier frame made, else --pass1 FILE loaded or pass 1 computed within
// `timeBudgetSeconds` (0: by particles).
const Pass1Solution& obtainPass1(const RenderJob& job, double timeBudgetSeconds,
                                 const Pass1IterationCallback& onIteration, double incrementalTimeBudgetSeconds = 0,
                                 std::optional<GatherMode> mode = std::nullopt) {
  job.shared.reused = job.shared.solution.has_value();
  if (job.shared.reused) return *job.shared.solution;
  if (!job.options.pass1File.empty()) return job.shared.solution.emplace(loadSolution(job.options.pass1File, job.scene));
  Pass1Settings settings =
      makePass1Settings(job.options.pass1, timeBudgetSeconds, job.options.seed, incrementalTimeBudgetSeconds);
  if (mode) TimedPass1::applyTo(*mode, settings);
  const Pass1Solution& solution = job.shared.solution.emplace(
      solvePass1(job.scene, settings, job.progress.callback(), &job.cancel, onIteration));
  warnIfPass1Unfinished(solution, job.cancel.cancelled());
  return solution;
}

std::string describePass1(const RenderJob& job, const Pass1Solution& solution) {
  const Pass1Statistics& s = solution.statistics;
  return "pass 1: " + std::to_string(s.iterations) + " iterations, " + std::to_string(s.particles) + " particles, " +
         std::to_string(solution.leafCount()) + " leaves, " + std::to_string(solution.links.size()) + " links" +
         (job.shared.reused                ? " (the first frame's)"
          : job.options.pass1File.empty() ? " in " + std::to_string(s.seconds) + " s"
                                          : " (loaded)");
}

FirstPassImageSettings firstPassSettings(const RenderJob& job, bool forGather) {
  FirstPassImageSettings imageSettings;
  imageSettings.width = job.width;
  imageSettings.height = job.height;
  imageSettings.samplesPerPixel =
      forGather ? kDefaultFirstPassSamples : job.options.samplesPerPixel.value_or(kDefaultFirstPassSamples);
  imageSettings.maxSpecularDepth = job.options.maxDepth;
  imageSettings.smooth = job.options.smoothShading;
  imageSettings.seed = job.options.seed;
  return imageSettings;
}

MethodResult renderFirstPass(const RenderJob& job, const std::vector<std::filesystem::path>& outputs,
                             const DisplaySettings& display) {
  const FirstPassImageSettings imageSettings = firstPassSettings(job, false);
  FirstPassImageSettings previewSettings = imageSettings;
  previewSettings.samplesPerPixel = std::min(imageSettings.samplesPerPixel, kPreviewSamples);
  Pass1IterationCallback preview;
  if (job.options.previewEvery > 0 && !job.shared.solution)
    preview = [&](const Pass1Solution& current, uint32_t iteration) {
      if (iteration % uint32_t(job.options.previewEvery) != 0) return;
      const RenderedImage image = renderFirstPassImage(job.scene, current, job.camera, previewSettings);
      for (const auto& output : outputs) writeImage(image, output, display);
    };
  const Pass1Solution& solution = obtainPass1(job, job.options.timeBudgetSeconds, preview);
  RenderedImage image = renderFirstPassImage(job.scene, solution, job.camera, imageSettings);
  return {std::move(image), describePass1(job, solution), job.cancel.cancelled()};
}

// Pass 1 (or its file), then the per-pixel final gather. Under --time, the budget is shared
// as TimedPass1 says (pass2_settings.h), with --pass1-share for pass 1's share.
MethodResult renderGather(const RenderJob& job, GatherMode mode) {
  const auto start = std::chrono::steady_clock::now();
  const double budget = job.options.timeBudgetSeconds;
  const bool computePass1 = job.options.pass1File.empty() && !job.shared.solution;
  const double share = job.options.pass1TimeShare.value_or(TimedPass1::share(mode));
  const Pass1Solution& solution =
      obtainPass1(job, computePass1 ? budget * share : 0, {}, computePass1 ? budget * TimedPass1::kIncrementalShare : 0,
                  mode);
  // Interrupted during pass 1: the rough image is all there is to show.
  if (job.cancel.cancelled())
    return {renderFirstPassImage(job.scene, solution, job.camera, firstPassSettings(job, true)),
            describePass1(job, solution), true};
  Pass2Settings settings;
  settings.width = job.width;
  settings.height = job.height;
  settings.mode = mode;
  settings.seed = job.options.seed;
  settings.maxDepth = job.options.maxDepth;
  if (job.options.alpha) settings.alpha = *job.options.alpha;
  if (job.options.mirrorLight) settings.mirrorLight = *job.options.mirrorLight;
  if (job.options.glassLight) settings.glassLight = *job.options.glassLight;
  if (job.options.rouletteControl) settings.rouletteControlVariate = *job.options.rouletteControl;
  if (job.options.shortRayFactor) settings.shortRayFactor = *job.options.shortRayFactor;
  if (job.options.linkStandIn) settings.linkStandInSolidAngle = *job.options.linkStandIn;
  if (job.options.causticStandIn) settings.causticStandIn = *job.options.causticStandIn;
  settings.smoothGather = job.options.smoothShading;
  // The tables count in the budget of the frame that builds them, as in renderFinalGather.
  const auto pass2Start = std::chrono::steady_clock::now();
  if (!job.shared.tables) job.shared.tables.emplace(buildGatherTables(solution, settings));
  if (budget > 0) {
    const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    settings.timeBudgetSeconds = std::max(1e-3, budget - used);
    settings.samplesPerPixel = job.options.samplesPerPixel.value_or(0);
  } else {
    settings.samplesPerPixel = job.options.samplesPerPixel.value_or(kDefaultGatherSamples);
  }
  Pass2RenderResult result =
      renderFinalGather(job.scene, *job.shared.tables, job.camera, settings, job.cancel, job.progress.callback());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - pass2Start).count();
  for (auto& [key, value] : result.image.metadata)
    if (key == "renderSeconds") value = std::to_string(result.seconds);
  return {std::move(result.image),
          describePass1(job, solution) + "; pass 2: " + std::to_string(result.samplesPerPixel) + " spp in " +
              std::to_string(result.seconds) + " s",
          result.interrupted};
}

}  // namespace

int runRender(const RenderOptions& options, CancelToken& cancel) {
  const std::filesystem::path scenePath = options.scene.empty() ? defaultScene() : options.scene;
  // Paths holding {camera} are checked once the cameras are known.
  for (const auto& output : options.outputs)
    if (output.string().find(kCameraPlaceholder) == std::string::npos) validateOutputPath(output);
  DisplaySettings display;
  display.ocioConfig = options.ocioConfig;
  display.view = options.view;
  display.exposureStops = options.exposureStops;
  validateDisplay(display, options.outputs);

  SceneDescription description = loadSceneWithWarnings(scenePath, options.allowExternalFiles);
  std::vector<Frame> frames = selectFrames(description, options.cameras, options.outputs);
  std::vector<std::pair<int, int>> sizes;
  for (Frame& frame : frames) {
    if (options.outputs.empty())
      frame.outputs.push_back(scenePath.stem().string() + (frames.size() > 1 ? "-" + frame.label : "") + ".exr");
    for (const auto& output : frame.outputs) validateOutputPath(output);
    int width = 0, height = 0;
    chooseResolution(options, frame.camera, width, height);
    checkResolution(width, height);
    sizes.emplace_back(width, height);
  }
  const auto threadLimit = limitThreads(options.threads);

  const RenderScene scene(std::move(description));
  SharedPasses shared;
  for (size_t k = 0; k < frames.size(); ++k) {
    const Frame& frame = frames[k];
    if (!options.quiet && frames.size() > 1)
      std::cerr << "twopass: frame " << k + 1 << " of " << frames.size() << ": camera \"" << frame.camera.name
                << "\"\n";
    ProgressBar progress(options.quiet ? ProgressBar::Mode::Quiet : ProgressBar::Mode::Auto);
    const RenderJob job{options, scene, frame.camera, sizes[k].first, sizes[k].second, cancel, progress, shared};
    MethodResult result = options.method == "firstpass" ? renderFirstPass(job, frame.outputs, display)
                          : options.method == "final"   ? renderGather(job, GatherMode::Final)
                          : options.method == "guided"  ? renderGather(job, GatherMode::Guided)
                                                        : renderPath(job);
    progress.finish();

    result.image.metadata.emplace_back("scene", std::filesystem::absolute(scenePath).string());
    result.image.metadata.emplace_back("camera", frame.camera.name);
    for (const auto& output : frame.outputs) {
      writeImage(result.image, output, display);
      if (!options.quiet) std::cerr << "twopass: wrote " << output.string() << "\n";
    }
    if (!options.quiet)
      std::cerr << "twopass: " << options.method << ": " << result.summary
                << (result.interrupted ? " (interrupted)" : "") << "\n";
    if (result.interrupted) return kExitInterrupted;
  }
  return kExitOk;
}

}  // namespace twopass::cli
