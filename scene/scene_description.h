// The editable scene: what the loader (or a test) produces, in world space, before any
// acceleration structure is built. Nothing here knows about either pass.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/math.h"
#include "scene/camera_path.h"
#include "materials/material.h"
#include "media/medium.h"

namespace twopass {

enum class TextureWrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };

// A decoded texture, linear RGB (sRGB-decoded already for base colour), row 0 at the top
// of the image (glTF UV (0,0) is the top-left corner).
struct Texture {
  std::string name;
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // width * height * 3
  TextureWrap wrapS = TextureWrap::Repeat;
  TextureWrap wrapT = TextureWrap::Repeat;
  bool nearest = false;  // magFilter NEAREST; otherwise bilinear
};

struct Camera {
  std::string name;
  Vec3 position{0.0f};
  Vec3 forward{0, 0, -1};  // unit, the viewing direction
  Vec3 up{0, 1, 0};        // unit, orthogonal to forward
  float yfov = 0.8f;       // vertical field of view, radians
  float aspectRatio = 0;   // width / height from the file; 0 when not given
};

enum class PunctualKind : uint8_t { Point, Spot, Directional };

// KHR_lights_punctual converted to radiometric units (Blender's importer convention):
// point and spot intensity in W/sr (candela / 683), directional irradiance in W/m^2 (lux / 683).
struct PunctualLight {
  std::string name;
  PunctualKind kind = PunctualKind::Point;
  Vec3 position{0.0f};
  Vec3 direction{0, 0, -1};  // unit; the direction light travels (spot and directional)
  Rgb intensity{0.0f};       // W/sr (point, spot) or W/m^2 (directional), colour included
  float innerConeAngle = 0;  // radians
  float outerConeAngle = kPi / 4;
};

// All triangles of the scene flattened to world space. Triangle t has vertices
// indices[3t..3t+2], CCW seen from its front; its geometric normal is
// normalize(cross(p1 - p0, p2 - p0)).
struct TriangleGeometry {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // per vertex, unit; empty when no mesh supplied normals
  std::vector<Vec2> uvs;      // per vertex; empty when no mesh supplied TEXCOORD_0
  std::vector<uint32_t> indices;
  std::vector<uint32_t> materialIds;  // per triangle
  std::vector<uint32_t> objectIds;    // per triangle: index into SceneDescription::objects

  size_t triangleCount() const { return materialIds.size(); }
};

// One glTF mesh primitive instanced by one node: a contiguous run of triangles.
struct SceneObject {
  std::string name;      // node name (or mesh name)
  std::string jsonPath;  // e.g. /nodes/4 -> /meshes/2/primitives/0
  uint32_t firstTriangle = 0;
  uint32_t triangleCount = 0;
};

struct SceneDescription {
  std::filesystem::path sourceFile;
  TriangleGeometry geometry;
  std::vector<SceneObject> objects;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Camera> cameras;
  // Per camera (same order; may be shorter, e.g. for scenes built in code): how it moves.
  // Pose at a time: cameraAt() (camera_path.h).
  std::vector<CameraPath> cameraPaths;
  std::vector<PunctualLight> lights;
  // Participating media (media/medium.h): none yet in any loaded scene.
  std::vector<HomogeneousMedium> media;
  MediumIndex sceneMedium = kVacuum;  // the medium filling the scene outside every volume
  std::vector<std::string> warnings;  // each unsupported feature once, with its JSON path
  size_t degenerateTrianglesSkipped = 0;

  Bounds3 bounds() const {
    Bounds3 b;
    for (const Vec3& p : geometry.positions) b.extend(p);
    return b;
  }
};

}  // namespace twopass
