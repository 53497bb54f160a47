// glTF materials -> the three-kind material model (materials/material.h), with the decoded
// base-colour textures.
#pragma once

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/gltf/gltf_common.h"
#include "scene/scene_description.h"

namespace twopass::gltf_detail {

// Converts every glTF material in order, so scene.materials[i] is /materials/i.
void convertMaterials(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root,
                      SceneDescription& scene);

// The glTF default material for primitives without one: white Lambertian (appended once).
uint32_t defaultMaterialIndex(SceneDescription& scene, size_t gltfMaterialCount);

}  // namespace twopass::gltf_detail
