// `twopass render`: load the scene, choose the frames and their outputs, hand them to the
// method layer (render/render_frames.h), and write each frame's images as it is done.
#include <algorithm>
#include <cmath>
#include <iostream>

#include "cli/batch_progress.h"
#include "cli/commands.h"
#include "cli/frame_resume.h"
#include "cli/progress_bar.h"
#include "cli/render_frames.h"
#include "cli/render_setup.h"
#include "core/error.h"
#include "image/display_transform.h"
#include "image/image_output.h"
#include "render/render_frames.h"
#include "scene/render_scene.h"

namespace twopass::cli {
namespace {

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
  width = kDefaultImageWidth;
  height = std::max(1, int(std::lround(kDefaultImageWidth / aspect)));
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

RenderRequest renderRequestFrom(const RenderOptions& options) {
  RenderRequest request;
  request.method = options.method;
  request.samplesPerPixel = options.samplesPerPixel;
  request.timeBudgetSeconds = options.timeBudgetSeconds;
  request.seed = options.seed;
  request.maxDepth = options.maxDepth;
  request.smoothShading = options.smoothShading;
  request.pass1 = {options.pass1.particles, options.pass1.eps, options.pass1.minAreaFraction,
                   options.pass1.memoryLimitBytes};
  request.pass1File = options.pass1File;
  request.pass1TimeShare = options.pass1TimeShare;
  request.previewEvery = options.previewEvery;
  request.radiosity = {options.elementSize, options.unshotFraction, options.ambient};
  request.photonMap = {options.photons, options.causticPhotons, options.neighbours, options.maxRadius,
                       options.photonFilter ? std::optional(PhotonFilter(*options.photonFilter)) : std::nullopt,
                       options.gatherRays};
  Pass2Settings& gather = request.gather;
  if (options.alpha) gather.alpha = *options.alpha;
  // A share asked for is a fixed share, unless the adaptive one is asked for too.
  if (options.alpha) gather.adaptiveShare = false;
  if (options.adaptiveShare) gather.adaptiveShare = *options.adaptiveShare;
  if (options.mirrorLight) gather.mirrorLight = *options.mirrorLight;
  if (options.glassLight) gather.glassLight = *options.glassLight;
  if (options.rouletteControl) gather.rouletteControlVariate = *options.rouletteControl;
  if (options.shortRayFactor) gather.shortRayFactor = *options.shortRayFactor;
  if (options.mediumPoints) gather.mediumPoints = *options.mediumPoints;
  if (options.linkStandIn) gather.linkStandInSolidAngle = *options.linkStandIn;
  if (options.causticStandIn) gather.causticStandIn = *options.causticStandIn;
  return request;
}

// Progress bars, warnings, previews and the outputs of each frame. In a batch of --frames
// (`existing` given) an interrupted frame is not written: a resumed batch would take it for
// a finished one.
class CommandLineObserver final : public RenderObserver {
 public:
  CommandLineObserver(const RenderOptions& options, const std::vector<Frame>& frames,
                      const std::filesystem::path& scenePath, const DisplaySettings& display,
                      const ExistingFrames* existing)
      : options_(options), frames_(frames), scenePath_(scenePath), display_(display), existing_(existing) {
    if (existing_) batch_.emplace(frames.size(), existing_->doneCount);
  }

  void frameStarted(size_t frame, size_t count) override {
    if (!options_.quiet && batch_)
      std::cerr << "twopass: " << batch_->startLine(*frames_[frame].number, frames_[frame].camera.name) << "\n";
    else if (!options_.quiet && count > 1)
      std::cerr << "twopass: frame " << frame + 1 << " of " << count << ": camera \"" << frames_[frame].camera.name
                << "\"\n";
    progress_.emplace(options_.quiet ? ProgressBar::Mode::Quiet : ProgressBar::Mode::Auto);
    if (batch_ && count > 1) progress_->setPrefix(batch_->barPrefix());
  }
  ProgressCallback progress() override { return progress_ ? progress_->callback() : ProgressCallback{}; }
  void warning(const std::string& message) override { std::cerr << "twopass: warning: " << message << "\n"; }
  void preview(size_t frame, const RenderedImage& image) override {
    for (const auto& output : frames_[frame].outputs) writeImage(image, output, display_);
  }
  void frameFinished(size_t frame, FrameResult& result) override {
    if (progress_) progress_->finish();
    result.image.metadata.emplace_back("scene", std::filesystem::absolute(scenePath_).string());
    result.image.metadata.emplace_back("camera", frames_[frame].camera.name);
    if (batch_) {
      for (const auto& [key, value] : result.image.metadata)
        if (key == kPass1HashKey) checkSamePass1(*existing_, value);  // before this run writes anything
      if (result.interrupted) {
        if (!options_.quiet)
          std::cerr << "twopass: frame " << *frames_[frame].number
                    << " interrupted: not written (the same command renders it again)\n";
        return;
      }
      batch_->frameDone(result.renderSeconds);
    }
    for (const auto& output : frames_[frame].outputs) {
      writeImage(result.image, output, display_);
      if (!options_.quiet) std::cerr << "twopass: wrote " << output.string() << "\n";
    }
    if (!options_.quiet)
      std::cerr << "twopass: " << options_.method << ": " << result.summary
                << (result.interrupted ? " (interrupted)" : "") << "\n";
  }

 private:
  const RenderOptions& options_;
  const std::vector<Frame>& frames_;
  const std::filesystem::path& scenePath_;
  const DisplaySettings& display_;
  const ExistingFrames* existing_;
  std::optional<BatchProgress> batch_;
  std::optional<ProgressBar> progress_;
};

// A batch resumed: the frames an earlier run finished are dropped from `frames` and
// `requests` (none with --overwrite). Returns the existing frames' record.
ExistingFrames skipRenderedFrames(const RenderOptions& options, const RenderScene& scene, std::vector<Frame>& frames,
                                  std::vector<FrameRequest>& requests) {
  ExistingFrames existing;
  if (!options.overwrite) {
    existing = findExistingFrames(frames, sceneHashText(scene), options.method);
    size_t kept = 0;
    for (size_t k = 0; k < frames.size(); ++k)
      if (!existing.done[k]) {
        if (kept != k) {
          frames[kept] = std::move(frames[k]);
          requests[kept] = requests[k];
        }
        ++kept;
      }
    if (!options.quiet && existing.doneCount > 0)
      std::cerr << "twopass: " << existing.doneCount << " of " << frames.size() << " frames are already rendered: "
                << (kept == 0 ? "nothing to do" : "skipped") << " (--overwrite renders them again)\n";
    frames.resize(kept);
    requests.resize(kept);
  }
  // A run killed while writing (SIGKILL, a node lost) leaves a temporary file beside the frame.
  for (const Frame& frame : frames)
    for (const auto& output : frame.outputs) removeTemporarySiblings(output);
  return existing;
}

}  // namespace

int runRender(const RenderOptions& options, CancelToken& cancel) {
  const std::filesystem::path scenePath = options.scene.empty() ? defaultScene() : options.scene;
  const bool batch = options.frames.has_value();
  // Paths holding {camera} (or, in a batch, a frame placeholder) are checked once expanded.
  for (const auto& output : options.outputs)
    if (output.string().find(kCameraPlaceholder) == std::string::npos && !(batch && hasFramePlaceholder(output.string())))
      validateOutputPath(output);
  DisplaySettings display;
  display.ocioConfig = options.ocioConfig;
  display.view = options.view;
  display.exposureStops = options.exposureStops;
  validateDisplay(display, options.outputs);

  SceneDescription description = loadSceneWithWarnings(scenePath, options.allowExternalFiles);
  std::vector<Frame> frames = selectFrames(description, options.cameras, options.outputs);
  if (options.outputs.empty())
    for (Frame& frame : frames)
      frame.outputs.push_back(scenePath.stem().string() + (frames.size() > 1 ? "-" + frame.label : "") +
                              (batch ? ".####" : "") + ".exr");
  if (batch) frames = animateFrames(description, frames, *options.frames, options.fps);
  std::vector<FrameRequest> requests;
  for (Frame& frame : frames) {
    for (const auto& output : frame.outputs) validateOutputPath(output);
    FrameRequest request{frame.camera, 0, 0, frame.number};
    chooseResolution(options, frame.camera, request.width, request.height);
    checkResolution(request.width, request.height);
    requests.push_back(request);
  }
  const auto threadLimit = limitThreads(options.threads);

  const RenderScene scene(std::move(description));
  ExistingFrames existing;
  if (batch) {
    existing = skipRenderedFrames(options, scene, frames, requests);
    if (frames.empty()) return kExitOk;
  }
  CommandLineObserver observer(options, frames, scenePath, display, batch ? &existing : nullptr);
  return renderFrames(scene, requests, renderRequestFrom(options), cancel, observer) ? kExitOk : kExitInterrupted;
}

}  // namespace twopass::cli
