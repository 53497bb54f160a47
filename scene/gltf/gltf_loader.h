// glTF 2.0 (.gltf with external or data: buffers, .glb) -> SceneDescription.
// What is supported, the units and the warnings: scene/gltf/README.md.
#pragma once

#include <filesystem>
#include <string>

#include "scene/scene_description.h"

namespace twopass {

struct GltfLoadOptions {
  // Buffer and image URIs may leave the scene file's folder (absolute paths, `..`).
  // Off by default so that a downloaded scene cannot read arbitrary files.
  bool allowExternalFiles = false;
};

// Loads the default scene (`scene`, else scene 0, else every root node). Throws InputError
// (one message naming the file and the JSON path or line:column) for bad input, SystemError
// when the file cannot be read. Unsupported features become SceneDescription::warnings.
SceneDescription loadGltfScene(const std::filesystem::path& file, const GltfLoadOptions& options = {});

// Selects by exact name, else by decimal index; "" -> the first camera. Throws InputError
// naming the file and listing the available camera names.
const Camera& selectCamera(const SceneDescription& scene, const std::string& nameOrIndex);

}  // namespace twopass
