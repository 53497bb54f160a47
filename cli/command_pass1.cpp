// `twopass pass1 SCENE -o FILE`: compute the view-independent radiosity solution once, for
// every later frame (`twopass render SCENE --method firstpass --pass1 FILE`).
#include <iostream>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/render_setup.h"
#include "core/error.h"
#include "pass1_solution/solution_file.h"
#include "render/render_frames.h"
#include "scene/render_scene.h"

namespace twopass::cli {
namespace {

class Pass1Observer final : public RenderObserver {
 public:
  explicit Pass1Observer(bool quiet) : progress_(quiet ? ProgressBar::Mode::Quiet : ProgressBar::Mode::Auto) {}
  ProgressCallback progress() override { return progress_.callback(); }
  void warning(const std::string& message) override {
    progress_.finish();
    std::cerr << "twopass: warning: " << message << "\n";
  }
  void finish() { progress_.finish(); }

 private:
  ProgressBar progress_;
};

}  // namespace

int runPassOne(const PassOneCommandOptions& options, CancelToken& cancel) {
  const auto folder = std::filesystem::absolute(options.output).parent_path();
  if (!std::filesystem::is_directory(folder))
    throw InputError("output " + options.output.string() + ": folder " + folder.string() + " does not exist");
  const auto threadLimit = limitThreads(options.threads);
  const RenderScene scene(loadSceneWithWarnings(options.scene, options.allowExternalFiles));
  RenderRequest request;
  request.pass1 = {options.pass1.particles, options.pass1.eps, options.pass1.minAreaFraction,
                   options.pass1.memoryLimitBytes};
  request.timeBudgetSeconds = options.timeBudgetSeconds;
  request.seed = options.seed;
  Pass1Observer observer(options.quiet);
  const Pass1Solution solution = computePass1(scene, request, cancel, observer);
  observer.finish();
  saveSolution(solution, options.output);
  if (!options.quiet) {
    const Pass1Statistics& s = solution.statistics;
    std::cerr << "twopass: pass 1: " << s.iterations << " iterations, " << s.particles << " particles in " << s.seconds
              << " s, unshot " << 100 * s.unshotFraction << "%, " << solution.leafCount() << " leaves, "
              << solution.links.size() << " links, " << solution.bytesUsed() / 1e6 << " MB\n"
              << "twopass: wrote " << options.output.string() << (cancel.cancelled() ? " (interrupted)" : "") << "\n";
  }
  return cancel.cancelled() ? kExitInterrupted : kExitOk;
}

}  // namespace twopass::cli
