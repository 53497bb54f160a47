// What every command that renders or solves shares: loading the scene with its warnings
// printed, and the thread limit.
#pragma once

#include <tbb/global_control.h>

#include <memory>

#include "cli/options.h"
#include "scene/scene_description.h"

namespace twopass::cli {

SceneDescription loadSceneWithWarnings(const std::filesystem::path& scene, bool allowExternalFiles);

// Limits TBB to `threads` workers for the lifetime of the returned object (0: all cores).
std::unique_ptr<tbb::global_control> limitThreads(int threads);

}  // namespace twopass::cli
