#include "render/render_frames.h"

#include <cstdio>

#include "core/error.h"
#include "pass1_hmcr/pass1_solver.h"
#include "render/render_methods.h"
#include "render/two_pass_budget.h"

namespace twopass {

bool renderFrames(const RenderScene& scene, std::span<const FrameRequest> frames, const RenderRequest& request,
                  const CancelToken& cancel, RenderObserver& observer) {
  const RenderMethod* method = findRenderMethod(request.method);
  if (!method) throw InputError("unknown method '" + request.method + "' (available: " + renderMethodNames() + ")");
  const std::string media = mediaIgnoredWarning(scene, "--method " + request.method, method->rendersMedia);
  if (!media.empty()) observer.warning(media);
  SharedPasses shared;
  const std::string sceneHash = sceneHashText(scene);
  std::string pass1Hash;  // once the solution exists
  for (size_t k = 0; k < frames.size(); ++k) {
    observer.frameStarted(k, frames.size());
    MethodContext context{scene, frames[k], request, shared, cancel, observer, k, std::chrono::steady_clock::now()};
    FrameResult result = method->renderFrame(context);
    auto& metadata = result.image.metadata;
    metadata.emplace_back(kSceneHashKey, sceneHash);
    if (shared.solution && pass1Hash.empty()) pass1Hash = hashText(hashSolution(*shared.solution));
    if (!pass1Hash.empty()) metadata.emplace_back(kPass1HashKey, pass1Hash);
    if (frames[k].frame) metadata.emplace_back(kFrameKey, std::to_string(*frames[k].frame));
    const bool interrupted = result.interrupted;
    observer.frameFinished(k, result);
    if (interrupted) return false;
  }
  return true;
}

std::string hashText(uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string sceneHashText(const RenderScene& scene) { return hashText(hashSceneForPass1(scene)); }

Pass1Solution computePass1(const RenderScene& scene, const RenderRequest& request, const CancelToken& cancel,
                           RenderObserver& observer) {
  const Pass1Settings settings = pass1SettingsFor(request.pass1, request.seed, request.timeBudgetSeconds);
  Pass1Solution solution = solvePass1(scene, settings, observer.progress(), &cancel);
  warnAboutPass1(solution, cancel.cancelled(), [&](const std::string& message) { observer.warning(message); });
  return solution;
}

}  // namespace twopass
