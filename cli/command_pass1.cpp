// `twopass pass1 SCENE -o FILE`: compute the view-independent radiosity solution once, for
// every later frame (`twopass render SCENE --method firstpass --pass1 FILE`).
#include <iostream>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/render_setup.h"
#include "core/error.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_hmcr/solution_file.h"
#include "scene/render_scene.h"

namespace twopass::cli {

int runPassOne(const PassOneCommandOptions& options, CancelToken& cancel) {
  const auto folder = std::filesystem::absolute(options.output).parent_path();
  if (!std::filesystem::is_directory(folder))
    throw InputError("output " + options.output.string() + ": folder " + folder.string() + " does not exist");
  const auto threadLimit = limitThreads(options.threads);
  const RenderScene scene(loadSceneWithWarnings(options.scene, options.allowExternalFiles));
  const Pass1Settings settings = makePass1Settings(options.pass1, options.timeBudgetSeconds, options.seed);
  ProgressBar progress(options.quiet ? ProgressBar::Mode::Quiet : ProgressBar::Mode::Auto);
  const Pass1Solution solution = solvePass1(scene, settings, progress.callback(), &cancel);
  progress.finish();
  warnIfPass1Unfinished(solution, cancel.cancelled());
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
