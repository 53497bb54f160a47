#include "scene/scene_builder.h"

namespace twopass {

uint32_t addMaterial(SceneDescription& scene, const Material& material) {
  scene.materials.push_back(material);
  return uint32_t(scene.materials.size() - 1);
}

namespace {

// Keeps the per-vertex arrays consistent: normals are only ever present when every mesh
// supplied them, so builders leave them empty; UVs are always filled here.
void appendVertex(TriangleGeometry& g, Vec3 position, Vec2 uv) {
  g.positions.push_back(position);
  g.uvs.push_back(uv);
}

void beginObject(SceneDescription& scene, const std::string& name) {
  SceneObject object;
  object.name = name;
  object.jsonPath = "(built in code)";
  object.firstTriangle = uint32_t(scene.geometry.triangleCount());
  scene.objects.push_back(object);
}

void appendTriangleIndices(SceneDescription& scene, uint32_t a, uint32_t b, uint32_t c, uint32_t material) {
  TriangleGeometry& g = scene.geometry;
  g.indices.insert(g.indices.end(), {a, b, c});
  g.materialIds.push_back(material);
  g.objectIds.push_back(uint32_t(scene.objects.size() - 1));
  scene.objects.back().triangleCount += 1;
}

}  // namespace

void addTriangle(SceneDescription& scene, Vec3 p0, Vec3 p1, Vec3 p2, uint32_t material, const std::string& name) {
  beginObject(scene, name);
  TriangleGeometry& g = scene.geometry;
  const uint32_t base = uint32_t(g.positions.size());
  appendVertex(g, p0, {0, 0});
  appendVertex(g, p1, {1, 0});
  appendVertex(g, p2, {0, 1});
  appendTriangleIndices(scene, base, base + 1, base + 2, material);
}

void addQuad(SceneDescription& scene, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t material, const std::string& name) {
  beginObject(scene, name);
  TriangleGeometry& g = scene.geometry;
  const uint32_t base = uint32_t(g.positions.size());
  appendVertex(g, p0, {0, 0});
  appendVertex(g, p1, {1, 0});
  appendVertex(g, p2, {1, 1});
  appendVertex(g, p3, {0, 1});
  appendTriangleIndices(scene, base, base + 1, base + 2, material);
  appendTriangleIndices(scene, base, base + 2, base + 3, material);
}

void addBox(SceneDescription& scene, Vec3 lo, Vec3 hi, uint32_t material, bool inward, const std::string& name) {
  // Corners indexed by bits (x, y, z): 0 = lower, 1 = upper.
  auto c = [&](int x, int y, int z) { return Vec3(x ? hi.x : lo.x, y ? hi.y : lo.y, z ? hi.z : lo.z); };
  // Each face CCW seen from outside the box.
  const Vec3 faces[6][4] = {
      {c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)},  // -x
      {c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)},  // +x
      {c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)},  // -y
      {c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)},  // +y
      {c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)},  // -z
      {c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)},  // +z
  };
  static const char* kFaceNames[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};
  for (int f = 0; f < 6; ++f) {
    const Vec3* q = faces[f];
    if (inward)
      addQuad(scene, q[0], q[3], q[2], q[1], material, name + kFaceNames[f]);
    else
      addQuad(scene, q[0], q[1], q[2], q[3], material, name + kFaceNames[f]);
  }
}

}  // namespace twopass
