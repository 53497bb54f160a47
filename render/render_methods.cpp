#include "render/render_methods.h"

#include <algorithm>
#include <array>

#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_solution/solution_file.h"
#include "pass2_gather/gather_integrator.h"
#include "path_tracer/path_integrator.h"
#include "radiosity/radiosity_image.h"
#include "render/method_frame.h"
#include "render/photonmap_frame.h"
#include "render/two_pass_budget.h"

namespace twopass {
namespace {

using Clock = std::chrono::steady_clock;

// --preview-every rewrites the image while pass 1 runs: cheap, edges may alias.
constexpr int kPreviewSamples = 4;

enum class Pass1Origin { Computed, Loaded, EarlierFrame };

// The solution an earlier frame made, else the request's file loaded, else pass 1 computed
// within `timeBudgetSeconds` (0: by particles).
Pass1Origin obtainPass1(MethodContext& c, double timeBudgetSeconds, const Pass1IterationCallback& onIteration = {},
                        double incrementalTimeBudgetSeconds = 0, std::optional<GatherMode> gather = std::nullopt) {
  if (c.shared.solution) return Pass1Origin::EarlierFrame;
  if (!c.request.pass1File.empty()) {
    c.shared.solution.emplace(loadSolution(c.request.pass1File, c.scene));
    return Pass1Origin::Loaded;
  }
  const Pass1Settings settings =
      pass1SettingsFor(c.request.pass1, c.request.seed, timeBudgetSeconds, incrementalTimeBudgetSeconds, gather);
  const Pass1Solution& solution =
      c.shared.solution.emplace(solvePass1(c.scene, settings, c.observer.progress(), &c.cancel, onIteration));
  warnAboutPass1(solution, c.cancel.cancelled(), [&](const std::string& message) { c.observer.warning(message); });
  return Pass1Origin::Computed;
}

std::string describePass1(const Pass1Solution& solution, Pass1Origin origin) {
  const Pass1Statistics& s = solution.statistics;
  return "pass 1: " + std::to_string(s.iterations) + " iterations, " + std::to_string(s.particles) + " particles, " +
         std::to_string(solution.leafCount()) + " leaves, " + std::to_string(solution.links.size()) + " links" +
         (origin == Pass1Origin::EarlierFrame ? " (the first frame's)"
          : origin == Pass1Origin::Loaded     ? " (loaded)"
                                              : " in " + std::to_string(s.seconds) + " s");
}

FirstPassImageSettings firstPassSettings(const MethodContext& c, int samplesPerPixel) {
  FirstPassImageSettings settings;
  setFrame(settings, c);
  settings.samplesPerPixel = samplesPerPixel;
  settings.smooth = c.request.smoothShading;
  return settings;
}

FrameResult renderPathFrame(MethodContext& c) {
  PathTracerSettings settings;
  setFrame(settings, c);
  settings.timeBudgetSeconds = c.request.timeBudgetSeconds;
  // Under a time budget alone the sample count is open-ended.
  settings.samplesPerPixel = c.request.samplesPerPixel.value_or(c.request.timeBudgetSeconds > 0 ? 0 : settings.samplesPerPixel);
  CameraRenderResult render = renderPathTraced(c.scene, c.frame.camera, settings, c.cancel, c.observer.progress(), c.start);
  const std::string summary =
      std::to_string(render.samplesPerPixel) + " spp in " + std::to_string(render.seconds) + " s";
  return frameResult(std::move(render), c, summary);
}

// Pass 1 with the whole budget, then the image at its sample count.
FrameResult renderFirstPassFrame(MethodContext& c) {
  const FirstPassImageSettings settings =
      firstPassSettings(c, c.request.samplesPerPixel.value_or(FirstPassImageSettings{}.samplesPerPixel));
  Pass1IterationCallback preview;
  if (c.request.previewEvery > 0 && !c.shared.solution) {
    FirstPassImageSettings previewSettings = settings;
    previewSettings.samplesPerPixel = std::min(settings.samplesPerPixel, kPreviewSamples);
    preview = [&c, previewSettings](const Pass1Solution& current, uint32_t iteration) {
      if (iteration % uint32_t(c.request.previewEvery) != 0) return;
      c.observer.preview(c.frameIndex, renderFirstPassImage(c.scene, current, c.frame.camera, previewSettings));
    };
  }
  const Pass1Origin origin = obtainPass1(c, c.request.timeBudgetSeconds, preview);
  const Pass1Solution& solution = *c.shared.solution;
  // Interrupted during pass 1: the rough image of what was solved is still shown in full.
  const bool interruptedBefore = c.cancel.cancelled();
  const CancelToken notCancelled;
  CameraRenderResult render = renderFirstPass(c.scene, solution, c.frame.camera, settings,
                                              interruptedBefore ? notCancelled : c.cancel, c.observer.progress());
  render.interrupted |= interruptedBefore;
  FrameResult result = frameResult(std::move(render), c, describePass1(solution, origin));
  result.pass1Reused = origin != Pass1Origin::Computed;
  return result;
}

// Pass 1 (or its file), then the per-pixel gather. Under a time budget, shared as
// TwoPassBudget says; the gather tables count in the budget of the frame that builds them.
FrameResult renderGatherFrame(MethodContext& c, GatherMode mode) {
  const double budget = c.request.timeBudgetSeconds;
  const bool computePass1 = c.request.pass1File.empty() && !c.shared.solution;
  const double share = c.request.pass1TimeShare.value_or(TwoPassBudget::share(mode));
  const Pass1Origin origin = obtainPass1(c, computePass1 ? budget * share : 0, {},
                                         computePass1 ? budget * TwoPassBudget::kIncrementalShare : 0, mode);
  const Pass1Solution& solution = *c.shared.solution;
  // Interrupted during pass 1: the rough image is all there is to show.
  if (c.cancel.cancelled()) {
    const CancelToken notCancelled;
    CameraRenderResult render = renderFirstPass(c.scene, solution, c.frame.camera,
                                                firstPassSettings(c, FirstPassImageSettings{}.samplesPerPixel),
                                                notCancelled, {});
    render.interrupted = true;
    return frameResult(std::move(render), c, describePass1(solution, origin));
  }
  Pass2Settings settings = c.request.gather;
  setFrame(settings, c);
  settings.mode = mode;
  settings.smoothGather = c.request.smoothShading;
  const auto pass2Start = Clock::now();
  if (budget > 0) {
    settings.timeBudgetSeconds = std::max(1e-3, budget - std::chrono::duration<double>(pass2Start - c.start).count());
    settings.samplesPerPixel = c.request.samplesPerPixel.value_or(0);
  } else {
    settings.timeBudgetSeconds = 0;
    settings.samplesPerPixel = c.request.samplesPerPixel.value_or(Pass2Settings{}.samplesPerPixel);
  }
  if (!c.shared.tables) c.shared.tables.emplace(buildGatherTables(c.scene, solution, settings));
  CameraRenderResult render =
      renderFinalGather(c.scene, *c.shared.tables, c.frame.camera, settings, c.cancel, c.observer.progress(), pass2Start);
  const std::string summary = describePass1(solution, origin) + "; pass 2: " + std::to_string(render.samplesPerPixel) +
                              " spp in " + std::to_string(render.seconds) + " s";
  FrameResult result = frameResult(std::move(render), c, summary);
  result.pass1Reused = origin != Pass1Origin::Computed;
  return result;
}

// The radiosity baseline's share of a time budget for its solve; the image (no noise of its
// own, 16 jittered samples for the edges) takes well under the rest on the library's scenes.
constexpr double kRadiositySolveShare = 0.9;

std::string percent(double fraction) {
  const std::string text = std::to_string(100 * fraction);
  return text.substr(0, text.find('.') + 3) + "%";
}

// The solve (once per run, within the budget's share), then the image.
FrameResult renderRadiosityFrame(MethodContext& c) {
  const double budget = c.request.timeBudgetSeconds;
  const bool computed = !c.shared.radiosity;
  if (computed) {
    RadiositySettings settings;
    settings.elementSize = c.request.radiosity.elementSize.value_or(settings.elementSize);
    settings.unshotFraction = c.request.radiosity.unshotFraction.value_or(settings.unshotFraction);
    settings.seed = c.request.seed;
    settings.timeBudgetSeconds = budget * kRadiositySolveShare;
    const RadiositySolution& solution =
        c.shared.radiosity.emplace(solveRadiosity(c.scene, settings, c.observer.progress(), &c.cancel));
    const RadiosityStatistics& s = solution.statistics;
    if (!s.interrupted && s.unshotFraction() > settings.unshotFraction)
      c.observer.warning("radiosity stopped by the time budget at unshot " + percent(s.unshotFraction()) +
                         " (target " + percent(settings.unshotFraction) + "): the ambient term stands in for the rest");
  }
  const RadiositySolution& solution = *c.shared.radiosity;
  RadiosityImageSettings settings;
  setFrame(settings, c);
  settings.samplesPerPixel = c.request.samplesPerPixel.value_or(settings.samplesPerPixel);
  settings.smooth = c.request.smoothShading;
  settings.ambient = c.request.radiosity.ambient;
  if (budget > 0) settings.timeBudgetSeconds = std::max(1e-3, budget - secondsSince(c.start));
  // Interrupted during the solve: the image of what was shot is still shown in full.
  const bool interruptedBefore = c.cancel.cancelled();
  const CancelToken notCancelled;
  CameraRenderResult render = renderRadiosity(c.scene, solution, c.frame.camera, settings,
                                              interruptedBefore ? notCancelled : c.cancel, c.observer.progress(),
                                              Clock::now());
  render.interrupted |= interruptedBefore;
  const RadiosityStatistics& s = solution.statistics;
  const std::string summary =
      std::to_string(solution.mesh.elements().size()) + " elements, " + std::to_string(s.shots) +
      " shots, unshot " + percent(s.unshotFraction()) +
      (computed ? " in " + std::to_string(s.seconds) + " s" : " (the first frame's)") + "; image " +
      std::to_string(render.samplesPerPixel) + " spp in " + std::to_string(render.seconds) + " s";
  FrameResult result = frameResult(std::move(render), c, summary);
  result.pass1Reused = !computed;
  return result;
}

FrameResult renderFinalFrame(MethodContext& c) { return renderGatherFrame(c, GatherMode::Final); }
FrameResult renderGuidedFrame(MethodContext& c) { return renderGatherFrame(c, GatherMode::Guided); }

constexpr std::array<RenderMethod, 6> kMethods{{
    {"final", "pass 1 + final gather",
     kCommonOptions | kPass1Options | kGatherOptions | kFinalGatherOptions, renderFinalFrame, true},
    {"guided", "unbiased, link-guided", kCommonOptions | kPass1Options | kGatherOptions, renderGuidedFrame, true},
    {"firstpass", "pass 1 shown directly", kCommonOptions | kPass1Options | kPreviewOptions, renderFirstPassFrame,
     true},
    {"path", "the reference path tracer", kCommonOptions, renderPathFrame, true},
    {"radiosity", "the lecture's progressive-refinement radiosity, a baseline", kCommonOptions | kRadiosityOptions,
     renderRadiosityFrame},
    {"photonmap", "Jensen's photon mapping with a final gather, a baseline", kCommonOptions | kPhotonMapOptions,
     renderPhotonMapFrame},
}};

}  // namespace

std::span<const RenderMethod> renderMethods() { return kMethods; }

const RenderMethod* findRenderMethod(std::string_view name) {
  for (const RenderMethod& method : kMethods)
    if (method.name == name) return &method;
  return nullptr;
}

std::string mediaIgnoredWarning(const RenderScene& scene, std::string_view what, bool rendersMedia) {
  if (rendersMedia || scene.description().media.empty()) return {};
  std::string names;
  for (const RenderMethod& method : kMethods)
    if (method.rendersMedia) names += (names.empty() ? "" : ", ") + std::string(method.name);
  return std::string(what) + " does not render participating media yet: every medium acts as vacuum (--method " +
         names + " renders them)";
}

std::string renderMethodNames() {
  std::string names;
  for (const RenderMethod& method : kMethods) names += (names.empty() ? "" : ", ") + std::string(method.name);
  return names;
}

}  // namespace twopass
