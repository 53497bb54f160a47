// Participating media from glTF (scene/gltf/README.md, "Participating media"): the medium
// inside closed meshes of a material (KHR_materials_volume, KHR_materials_volume_scatter,
// TWOPASS_materials_medium), the medium filling the scene (TWOPASS_scene_medium), and the
// check that every mesh bounding a medium is a closed, outward-facing surface.
#pragma once

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/gltf/gltf_common.h"
#include "scene/scene_description.h"

namespace twopass::gltf_detail {

// The single-scattering albedo whose multiple-scattering albedo (the colour a thick medium
// shows) is `multiscatter`: Kulla & Conty 2017, the fit KHR_materials_volume_scatter quotes.
// 0 -> 0 and 1 -> 1 exactly; increasing on [0, 1].
double singleScatterAlbedo(double multiscatter);
// Its inverse (the same fit solved for the multiple-scattering albedo), for tests and tools.
double multiscatterAlbedo(double singleScatter);

// The interior medium of one material, from the "extensions" object of /materials/N (may be
// null): appended to scene.media and referenced by material.interiorMedium. `path` is
// /materials/N. Called once the material's kind is known (only glass lets light in).
void convertMaterialMedium(LoadContext& ctx, const nlohmann::json* extensions, const std::string& path,
                           Material& material, SceneDescription& scene);

// TWOPASS_scene_medium on the loaded scene -> scene.media and scene.sceneMedium.
void convertSceneMedium(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root,
                        SceneDescription& scene);

// Every mesh with triangles of a material that has a medium must be closed (each welded edge
// shared by exactly two triangles of opposite orientation) and enclose a positive volume.
// Throws InputError naming /meshes/M and the material. Needs the built geometry.
void checkMediumVolumes(const LoadContext& ctx, const tinygltf::Model& model, const SceneDescription& scene);

}  // namespace twopass::gltf_detail
