#include "render/render_frames.h"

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
  for (size_t k = 0; k < frames.size(); ++k) {
    observer.frameStarted(k, frames.size());
    MethodContext context{scene, frames[k], request, shared, cancel, observer, k, std::chrono::steady_clock::now()};
    FrameResult result = method->renderFrame(context);
    const bool interrupted = result.interrupted;
    observer.frameFinished(k, result);
    if (interrupted) return false;
  }
  return true;
}

Pass1Solution computePass1(const RenderScene& scene, const RenderRequest& request, const CancelToken& cancel,
                           RenderObserver& observer) {
  const std::string media = mediaIgnoredWarning(scene, "pass 1", false);
  if (!media.empty()) observer.warning(media);
  const Pass1Settings settings = pass1SettingsFor(request.pass1, request.seed, request.timeBudgetSeconds);
  Pass1Solution solution = solvePass1(scene, settings, observer.progress(), &cancel);
  const std::string warning = pass1UnfinishedWarning(solution, cancel.cancelled());
  if (!warning.empty()) observer.warning(warning);
  return solution;
}

}  // namespace twopass
