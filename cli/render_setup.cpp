#include "cli/render_setup.h"

#include <iostream>
#include <sstream>

#include "scene/gltf/gltf_loader.h"

namespace twopass::cli {

SceneDescription loadSceneWithWarnings(const std::filesystem::path& scene, bool allowExternalFiles) {
  GltfLoadOptions loadOptions;
  loadOptions.allowExternalFiles = allowExternalFiles;
  SceneDescription description = loadGltfScene(scene, loadOptions);
  for (const std::string& warning : description.warnings) std::cerr << "twopass: warning: " << warning << "\n";
  return description;
}

std::unique_ptr<tbb::global_control> limitThreads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(threads));
}

Pass1Settings makePass1Settings(const Pass1Options& options, double timeBudgetSeconds, uint64_t seed,
                                double incrementalTimeBudgetSeconds) {
  Pass1Settings settings;
  settings.seed = seed;
  settings.timeBudgetSeconds = timeBudgetSeconds;
  settings.incrementalTimeBudgetSeconds = incrementalTimeBudgetSeconds;
  // A time budget alone decides when to stop; an explicit particle count is a second limit.
  settings.particles = options.particles.value_or(timeBudgetSeconds > 0 ? 0 : settings.particles);
  if (options.eps) settings.eps = *options.eps;
  if (options.minAreaFraction) settings.minAreaFraction = *options.minAreaFraction;
  return settings;
}

bool warnIfPass1Unfinished(const Pass1Solution& solution, bool interrupted) {
  const Pass1Statistics& s = solution.statistics;
  if (!(s.unshotFraction >= solution.settings.incrementalUnshotFraction)) return false;
  std::ostringstream message;
  message.precision(3);
  // A particle budget can run out before the incremental phase ends too (--particles).
  const bool byParticles = solution.settings.particles > 0 && s.particles >= solution.settings.particles;
  message << "twopass: warning: pass 1 stopped "
          << (interrupted ? "(interrupted)" : byParticles ? "by its particle budget" : "by its time budget") << " after "
          << s.iterations << " iterations with " << 100 * s.unshotFraction
          << "% of the emitted power not yet distributed (the incremental phase goes on to "
          << 100 * solution.settings.incrementalUnshotFraction
          << "%): the first pass lacks that light and 'final' comes out darker; give more --time, a "
             "larger --pass1-share, or --particles\n";
  std::cerr << message.str();
  return true;
}

}  // namespace twopass::cli
