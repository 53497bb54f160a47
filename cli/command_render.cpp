// `twopass render`: load, build the render-ready scene, run a method, write every output.
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "core/error.h"
#include "image/display_transform.h"
#include "image/image_output.h"
#include "path_tracer/path_integrator.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass::cli {
namespace {

constexpr int kDefaultWidth = 640;
constexpr int kDefaultSamplesPerPixel = 64;

std::filesystem::path defaultScene() {
  return std::filesystem::path(TWOPASS_SCENES_DIR) / "cornell-box" / "cornell-box.gltf";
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

void printWarnings(const SceneDescription& scene) {
  for (const std::string& warning : scene.warnings) std::cerr << "twopass: warning: " << warning << "\n";
}

}  // namespace

int runRender(const RenderOptions& options, CancelToken& cancel) {
  const std::filesystem::path scenePath = options.scene.empty() ? defaultScene() : options.scene;
  std::vector<std::filesystem::path> outputs = options.outputs;
  if (outputs.empty()) outputs.push_back(scenePath.stem().string() + ".exr");
  for (const auto& output : outputs) validateOutputPath(output);
  DisplaySettings display;
  display.ocioConfig = options.ocioConfig;
  display.view = options.view;
  display.exposureStops = options.exposureStops;
  validateDisplay(display, outputs);

  GltfLoadOptions loadOptions;
  loadOptions.allowExternalFiles = options.allowExternalFiles;
  SceneDescription description = loadGltfScene(scenePath, loadOptions);
  printWarnings(description);
  const Camera camera = selectCamera(description, options.camera);

  std::unique_ptr<tbb::global_control> threadLimit;
  if (options.threads > 0)
    threadLimit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, options.threads);

  PathTracerSettings settings;
  chooseResolution(options, camera, settings.width, settings.height);
  checkResolution(settings.width, settings.height);
  settings.timeBudgetSeconds = options.timeBudgetSeconds;
  // Under a time budget alone the sample count is open-ended; otherwise 64 by default.
  settings.samplesPerPixel = options.samplesPerPixel.value_or(options.timeBudgetSeconds > 0 ? (1 << 24) : kDefaultSamplesPerPixel);
  settings.maxDepth = options.maxDepth;
  settings.seed = options.seed;

  const RenderScene scene(std::move(description));
  ProgressBar progress(options.quiet ? ProgressBar::Mode::Quiet : ProgressBar::Mode::Auto);
  PathRenderResult result = renderPathTraced(scene, camera, settings, cancel, progress.callback());
  progress.finish();

  result.image.metadata.emplace_back("scene", std::filesystem::absolute(scenePath).string());
  result.image.metadata.emplace_back("camera", camera.name);
  for (const auto& output : outputs) {
    writeImage(result.image, output, display);
    if (!options.quiet) std::cerr << "twopass: wrote " << output.string() << "\n";
  }
  if (!options.quiet)
    std::cerr << "twopass: " << result.samplesPerPixel << " spp in " << result.seconds << " s"
              << (result.interrupted ? " (interrupted)" : "") << "\n";
  return result.interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace twopass::cli
