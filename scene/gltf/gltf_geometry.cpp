#include "scene/gltf/gltf_geometry.h"

#include <cmath>

#include "scene/gltf/gltf_accessors.h"
#include "scene/gltf/gltf_animation.h"
#include "scene/gltf/gltf_materials.h"
#include "scene/gltf/gltf_nodes.h"

namespace twopass::gltf_detail {
namespace {

// Far beyond any scene we render (the kitchen has 1M triangles); refusing earlier keeps a
// hostile file from making us allocate without bound.
constexpr uint64_t kMaxTriangles = 200'000'000;
constexpr uint64_t kMaxVertices = 400'000'000;

struct PrimitivePlan {
  int node = -1, mesh = -1, primitive = -1;
  const Mat4d* world = nullptr;
  AccessorView positions, normals, uvs, indices;
  bool hasNormals = false, hasUvs = false, hasIndices = false;
  int mode = TINYGLTF_MODE_TRIANGLES;
  size_t sequenceLength = 0;  // index count, or vertex count without indices
  size_t triangles = 0;
  std::string path;  // /meshes/M/primitives/K
};

size_t triangleCount(int mode, size_t n) {
  if (mode == TINYGLTF_MODE_TRIANGLES) return n / 3;
  return n >= 3 ? n - 2 : 0;  // strip or fan
}

// The k-th triangle of a sequence in glTF's order (CCW stays CCW).
void sequenceTriangle(int mode, size_t t, size_t v[3]) {
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    v[0] = 3 * t, v[1] = 3 * t + 1, v[2] = 3 * t + 2;
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    v[0] = t, v[1] = t + 1 + t % 2, v[2] = t + 2 - t % 2;
  } else {  // fan
    v[0] = t + 1, v[1] = t + 2, v[2] = 0;
  }
}

const char* modeName(int mode) {
  static const char* const names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
  return mode >= 0 && mode < 4 ? names[mode] : "?";
}

class GeometryBuilder {
 public:
  GeometryBuilder(LoadContext& ctx, const tinygltf::Model& model, SceneDescription& scene)
      : ctx_(ctx), model_(model), scene_(scene), gltfMaterialCount_(scene.materials.size()) {}

  void build(const NodeTraversal& nodes) {
    std::vector<PrimitivePlan> plans;
    for (int n : nodes.order) {
      const tinygltf::Node& node = model_.nodes[size_t(n)];
      if (node.mesh < 0) continue;
      const tinygltf::Mesh& mesh = model_.meshes[size_t(node.mesh)];
      for (size_t k = 0; k < mesh.primitives.size(); ++k) plan(n, node.mesh, int(k), &nodes.world[size_t(n)], plans);
    }
    uint64_t triangles = 0, vertices = 0;
    for (const auto& p : plans) {
      needNormals_ = needNormals_ || p.hasNormals;
      needUvs_ = needUvs_ || p.hasUvs;
    }
    // Counted before anything is allocated, naming the instance that passes the limit (sizes
    // below it also keep every index and triangle number within 32 bits).
    for (const auto& p : plans) {
      triangles += p.triangles;
      vertices += (p.hasNormals || !needNormals_) ? p.positions.count : 3 * uint64_t(p.triangles);
      if (triangles > kMaxTriangles || vertices > kMaxVertices)
        ctx_.fail(jsonPath("nodes", size_t(p.node)) + " -> " + p.path,
                  "brings the scene to " + std::to_string(triangles) + " triangles / " + std::to_string(vertices) +
                      " vertices, beyond the loader's limit (" + std::to_string(kMaxTriangles) + " / " +
                      std::to_string(kMaxVertices) + ")");
    }
    auto& g = scene_.geometry;
    g.positions.reserve(size_t(vertices));
    if (needNormals_) g.normals.reserve(size_t(vertices));
    if (needUvs_) g.uvs.reserve(size_t(vertices));
    g.indices.reserve(size_t(triangles) * 3);
    g.materialIds.reserve(size_t(triangles));
    g.objectIds.reserve(size_t(triangles));
    for (const auto& p : plans) emit(p);
    if (totalDegenerate_ > 0) {
      const std::string kind = "degenerate (zero-area) triangles skipped (" + std::to_string(totalDegenerate_) + ")";
      for (const auto& where : degenerateWhere_) ctx_.warnings.add(kind, where);
    }
    scene_.degenerateTrianglesSkipped = totalDegenerate_;
  }

 private:
  void plan(int node, int meshIndex, int k, const Mat4d* world, std::vector<PrimitivePlan>& plans) {
    const tinygltf::Primitive& prim = model_.meshes[size_t(meshIndex)].primitives[size_t(k)];
    PrimitivePlan p;
    p.node = node, p.mesh = meshIndex, p.primitive = k, p.world = world;
    p.path = jsonPath("meshes", size_t(meshIndex)) + "/primitives/" + std::to_string(k);
    p.mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (p.mode < TINYGLTF_MODE_TRIANGLES) {
      ctx_.warnings.add("points and lines primitives (skipped)", p.path + " (" + modeName(p.mode) + ")");
      return;
    }
    if (p.mode > TINYGLTF_MODE_TRIANGLE_FAN) ctx_.fail(p.path + "/mode", "unknown primitive mode");
    auto attribute = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int position = attribute("POSITION");
    if (position < 0) ctx_.fail(p.path + "/attributes", "has no POSITION");
    p.positions = viewAccessor(ctx_, model_, position, AccessorUse::Position, p.path + "/attributes/POSITION");
    if (const int a = attribute("NORMAL"); a >= 0) {
      p.normals = viewAccessor(ctx_, model_, a, AccessorUse::Normal, p.path + "/attributes/NORMAL");
      p.hasNormals = true;
      sameCount(p, p.normals, "NORMAL");
    }
    if (const int a = attribute("TEXCOORD_0"); a >= 0) {
      p.uvs = viewAccessor(ctx_, model_, a, AccessorUse::TexCoord, p.path + "/attributes/TEXCOORD_0");
      p.hasUvs = true;
      sameCount(p, p.uvs, "TEXCOORD_0");
    }
    if (prim.indices >= 0) {
      p.indices = viewAccessor(ctx_, model_, prim.indices, AccessorUse::Indices, p.path + "/indices");
      p.hasIndices = true;
    }
    p.sequenceLength = p.hasIndices ? p.indices.count : p.positions.count;
    if (p.mode == TINYGLTF_MODE_TRIANGLES && p.sequenceLength % 3 != 0)
      ctx_.warnings.add("TRIANGLES primitives whose index count is not a multiple of 3 (the rest is ignored)", p.path);
    p.triangles = triangleCount(p.mode, p.sequenceLength);
    plans.push_back(std::move(p));
  }

  void sameCount(const PrimitivePlan& p, const AccessorView& v, const char* name) {
    if (v.count != p.positions.count)
      ctx_.fail(p.path + "/attributes/" + name, "has " + std::to_string(v.count) + " elements but POSITION has " +
                                                    std::to_string(p.positions.count));
  }

  uint32_t vertexIndex(const PrimitivePlan& p, size_t position) {
    if (!p.hasIndices) return uint32_t(position);
    const uint32_t v = readIndex(p.indices, position);
    if (v >= p.positions.count)
      ctx_.fail(p.path, "index " + std::to_string(v) + " (element " + std::to_string(position) + " of /accessors/" +
                            std::to_string(p.indices.accessor) + ") is out of range: POSITION has " +
                            std::to_string(p.positions.count) + " vertices");
    return v;
  }

  Vec3 worldPosition(const PrimitivePlan& p, size_t i) {
    const Vec3 local = readVec3(p.positions, i);
    if (!isFinite(local))
      ctx_.fail(jsonPath("accessors", p.positions.accessor),
                "POSITION element " + std::to_string(i) + " is not finite (NaN or infinite)");
    const Vec3 w = p.world->transformPoint(local);
    if (!isFinite(w)) ctx_.fail(jsonPath("nodes", size_t(p.node)), "the world transform makes positions infinite");
    return w;
  }

  // Unit world normal, or zero when the data gives a zero-length one (replaced later). A NaN
  // or infinite component is bad data, not a missing normal: refused.
  Vec3 worldNormal(const PrimitivePlan& p, size_t i) {
    const Vec3 local = readVec3(p.normals, i);
    if (!isFinite(local))
      ctx_.fail(jsonPath("accessors", p.normals.accessor),
                "NORMAL element " + std::to_string(i) + " is not finite (NaN or infinite)");
    const Vec3 n = p.world->transformNormal(local);
    const float len = length(n);
    return std::isfinite(len) && len > 0 ? n / len : Vec3(0.0f);
  }

  Vec2 texCoord(const PrimitivePlan& p, size_t i) {
    if (!p.hasUvs) return Vec2();
    const Vec2 uv = readTexCoord(p.uvs, i);
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
      ctx_.fail(jsonPath("accessors", p.uvs.accessor),
                "TEXCOORD_0 element " + std::to_string(i) + " is not finite (NaN or infinite)");
    return uv;
  }

  void emit(const PrimitivePlan& p) {
    auto& g = scene_.geometry;
    const tinygltf::Node& node = model_.nodes[size_t(p.node)];
    const tinygltf::Primitive& prim = model_.meshes[size_t(p.mesh)].primitives[size_t(p.primitive)];
    const uint32_t material =
        prim.material >= 0 ? uint32_t(prim.material) : defaultMaterialIndex(scene_, gltfMaterialCount_);
    const uint32_t objectId = uint32_t(scene_.objects.size());
    SceneObject object;
    object.name = !node.name.empty() ? node.name
                  : !model_.meshes[size_t(p.mesh)].name.empty() ? model_.meshes[size_t(p.mesh)].name
                                                                : jsonPath("nodes", size_t(p.node));
    object.jsonPath = jsonPath("nodes", size_t(p.node)) + " -> " + p.path;
    object.firstTriangle = uint32_t(g.triangleCount());

    const bool flip = p.world->determinant3() < 0;  // mirrored: swap two indices to stay CCW
    const bool welded = p.hasNormals || !needNormals_;
    const uint32_t base = uint32_t(g.positions.size());
    std::vector<Vec3> world;  // flat-shaded primitives need positions by index
    if (welded) {
      for (size_t i = 0; i < p.positions.count; ++i) g.positions.push_back(worldPosition(p, i));
      if (p.hasNormals)
        for (size_t i = 0; i < p.normals.count; ++i) g.normals.push_back(worldNormal(p, i));
      if (needUvs_)
        for (size_t i = 0; i < p.positions.count; ++i) g.uvs.push_back(texCoord(p, i));
    } else {
      world.reserve(p.positions.count);
      for (size_t i = 0; i < p.positions.count; ++i) world.push_back(worldPosition(p, i));
    }
    const Vec3* positions = welded ? g.positions.data() + base : world.data();

    size_t degenerate = 0;
    for (size_t t = 0; t < p.triangles; ++t) {
      size_t seq[3];
      sequenceTriangle(p.mode, t, seq);
      uint32_t v[3] = {vertexIndex(p, seq[0]), vertexIndex(p, seq[1]), vertexIndex(p, seq[2])};
      if (flip) std::swap(v[1], v[2]);
      const Vec3 n = cross(positions[v[1]] - positions[v[0]], positions[v[2]] - positions[v[0]]);
      const float area2 = lengthSquared(n);
      if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] || !(area2 > 0) || !std::isfinite(area2)) {
        ++degenerate;
        continue;
      }
      if (welded) {
        for (uint32_t k : v) {
          g.indices.push_back(base + k);
          // Unusable shading normals take the geometric normal of a triangle using them.
          if (p.hasNormals && isBlack(g.normals[base + k])) g.normals[base + k] = n / std::sqrt(area2);
        }
      } else {
        const Vec3 unit = n / std::sqrt(area2);
        for (uint32_t k : v) {
          g.indices.push_back(uint32_t(g.positions.size()));
          g.positions.push_back(positions[k]);
          g.normals.push_back(unit);
          if (needUvs_) g.uvs.push_back(texCoord(p, k));
        }
      }
      g.materialIds.push_back(material);
      g.objectIds.push_back(objectId);
    }
    if (welded && p.hasNormals)  // normals of vertices no kept triangle uses
      for (size_t i = base; i < g.normals.size(); ++i)
        if (isBlack(g.normals[i])) g.normals[i] = Vec3(0, 0, 1);
    if (degenerate > 0) {
      totalDegenerate_ += degenerate;
      degenerateWhere_.push_back(object.jsonPath + " (" + std::to_string(degenerate) + ")");
    }
    object.triangleCount = uint32_t(g.triangleCount()) - object.firstTriangle;
    scene_.objects.push_back(std::move(object));
  }

  LoadContext& ctx_;
  const tinygltf::Model& model_;
  SceneDescription& scene_;
  const size_t gltfMaterialCount_;
  bool needNormals_ = false, needUvs_ = false;
  size_t totalDegenerate_ = 0;
  std::vector<std::string> degenerateWhere_;
};

}  // namespace

void buildGeometry(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root,
                   SceneDescription& scene) {
  const NodeTraversal nodes = traverseDefaultScene(ctx, model);
  GeometryBuilder(ctx, model, scene).build(nodes);
  const std::vector<int> cameraNodes = addCameras(ctx, model, nodes, scene);
  addCameraPaths(ctx, model, nodes.order, cameraNodes, scene);
  addLights(ctx, model, root, nodes, scene);
}

Camera autoCamera(const Bounds3& bounds) {
  Camera c;
  c.name = "auto";
  c.yfov = 40.0f * kPi / 180.0f;
  const Vec3 centre = bounds.center();
  const float radius = std::max(0.5f * length(bounds.diagonal()), 1e-6f);
  // From the front (+Z), to the right and above, as a person would first look at a model.
  const Vec3 toCamera = normalize(Vec3(0.45f, 0.35f, 1.0f));
  // The bounding sphere fits inside the vertical (and, for aspect >= 1, horizontal) field.
  const float distance = radius / std::sin(0.5f * c.yfov) * 1.05f;
  c.position = centre + toCamera * distance;
  c.forward = -toCamera;
  const Vec3 worldUp(0, 1, 0);
  c.up = normalize(worldUp - c.forward * dot(worldUp, c.forward));
  return c;
}

}  // namespace twopass::gltf_detail
