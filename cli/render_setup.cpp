#include "cli/render_setup.h"

#include <iostream>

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

}  // namespace twopass::cli
