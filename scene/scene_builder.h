// Building SceneDescriptions in code (tests, benchmarks, analytic scenes): append
// materials, triangles and quads without going through glTF.
#pragma once

#include <string>

#include "scene/scene_description.h"

namespace twopass {

// Appends a material, returns its id.
uint32_t addMaterial(SceneDescription& scene, const Material& material);

// Appends one object made of the triangle (p0, p1, p2), CCW seen from its front.
void addTriangle(SceneDescription& scene, Vec3 p0, Vec3 p1, Vec3 p2, uint32_t material,
                 const std::string& name = "triangle");

// Appends one object made of the planar quad p0 p1 p2 p3 (CCW seen from its front) as the
// two triangles (p0, p1, p2) and (p0, p2, p3), with UVs (0,0) (1,0) (1,1) (0,1).
void addQuad(SceneDescription& scene, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t material,
             const std::string& name = "quad");

// Appends the six faces of the axis-aligned box [lower, upper], facing inwards when
// `inward` (a room seen from inside), outwards otherwise.
void addBox(SceneDescription& scene, Vec3 lower, Vec3 upper, uint32_t material, bool inward,
            const std::string& name = "box");

}  // namespace twopass
