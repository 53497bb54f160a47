// glTF animations: the channels that move the cameras (their nodes and those nodes'
// ancestors) become SceneDescription::cameraPaths; everything else an animation could move
// (geometry, lights, morph weights, materials through KHR_animation_pointer) is rendered at
// rest, with one warning.
#pragma once

#include <vector>

#include <tiny_gltf.h>

#include "scene/gltf/gltf_common.h"
#include "scene/scene_description.h"

namespace twopass::gltf_detail {

// `cameraNodes[k]` is the node of scene.cameras[k] (addCameras); `sceneOrder` the nodes of
// the default scene. Throws InputError naming the JSON path for a bad channel or sampler: a
// target out of range, two channels on one property, an animated matrix node, an unknown
// interpolation, accessors of the wrong type, output counts that do not match the keyframes
// (three per keyframe for CUBICSPLINE), times that do not increase strictly, values that are
// not finite, zero-length rotations.
void addCameraPaths(LoadContext& ctx, const tinygltf::Model& model, const std::vector<int>& sceneOrder,
                    const std::vector<int>& cameraNodes, SceneDescription& scene);

}  // namespace twopass::gltf_detail
