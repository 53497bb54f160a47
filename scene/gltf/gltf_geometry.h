// The node hierarchy of the default scene flattened to world space: triangles (one
// SceneObject per node x primitive), perspective cameras and KHR_lights_punctual lights.
#pragma once

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/gltf/gltf_common.h"
#include "scene/scene_description.h"

namespace twopass::gltf_detail {

// Expects scene.materials to hold the converted glTF materials (the default one is added
// when a primitive has none).
void buildGeometry(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root,
                   SceneDescription& scene);

// A camera named "auto" looking at the centre of `bounds` from the front-right, above,
// far enough that the whole box is inside a 40 degree field of view (any aspect >= 1).
Camera autoCamera(const Bounds3& bounds);

}  // namespace twopass::gltf_detail
