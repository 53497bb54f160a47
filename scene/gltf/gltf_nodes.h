// The node hierarchy: local transforms, cycle and parent checks, the default scene's
// traversal, and the cameras and lights attached to its nodes.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "core/math.h"
#include "scene/gltf/gltf_common.h"
#include "scene/scene_description.h"

namespace twopass::gltf_detail {

struct NodeTraversal {
  std::vector<int> order;    // nodes of the default scene, parents before children
  std::vector<Mat4d> world;  // per node (identity for nodes outside the scene)
};

// Throws InputError for cycles (/nodes/N), nodes with two parents and bad transforms.
NodeTraversal traverseDefaultScene(const LoadContext& ctx, const tinygltf::Model& model);

Mat4d localTransform(const LoadContext& ctx, const tinygltf::Node& node, size_t index);

// Appends the perspective cameras in traversal order; returns the node of each.
std::vector<int> addCameras(LoadContext& ctx, const tinygltf::Model& model, const NodeTraversal& nodes,
                            SceneDescription& scene);
void addLights(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root, const NodeTraversal& nodes,
               SceneDescription& scene);

}  // namespace twopass::gltf_detail
