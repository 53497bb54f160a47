// Checks on the JSON before tinygltf sees it: every index reference, the buffers (files,
// data: URIs, the GLB BIN chunk) and the byte ranges of buffer views. tinygltf trusts some
// of these (it reads image buffer views unchecked) and reports others without a path, so
// they are checked here, each failure naming its JSON pointer.
#pragma once

#include <nlohmann/json.hpp>

#include "scene/gltf/gltf_common.h"
#include "scene/gltf/gltf_files.h"
#include "scene/gltf/gltf_source.h"

namespace twopass::gltf_detail {

void validateDocument(const LoadContext& ctx, const GltfSource& src, FileAccessGuard& guard);

// Warnings for unsupported extensions (anywhere, and in extensionsUsed/Required), sparse
// accessors, morph targets, skins and vertex colours (animations: gltf_animation.h).
void collectUnsupportedFeatures(LoadContext& ctx, const nlohmann::json& root);

// The lights array of KHR_lights_punctual (null when absent).
const nlohmann::json* punctualLightsArray(const nlohmann::json& root);

}  // namespace twopass::gltf_detail
