// The element hierarchy of pass 1: patches (input triangles, or coplanar triangle pairs
// forming an exact parallelogram) with lazily refined element trees, and clusters (a BVH
// over the diffuse patches) above them. Storage is arenas indexed by uint32, children of
// an element are four consecutive entries, nothing holds a pointer.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace twopass {

class RenderScene;

inline constexpr uint32_t kNoIndex = 0xffffffffu;

// What an ElementId names. Volume elements are the boxes of participating media
// (volume_elements.h); lights are the punctual lights of the scene (link sources only).
enum class ElementKind : uint8_t { Surface = 0, Cluster = 1, Volume = 2, Light = 3 };

// 2 bits of kind, 30 bits of index.
struct ElementId {
  uint32_t bits = kNoIndex;
  static constexpr ElementId make(ElementKind kind, uint32_t index) {
    return ElementId{(uint32_t(kind) << 30) | (index & 0x3fffffffu)};
  }
  constexpr ElementKind kind() const { return ElementKind(bits >> 30); }
  constexpr uint32_t index() const { return bits & 0x3fffffffu; }
  constexpr bool valid() const { return bits != kNoIndex; }
  constexpr bool operator==(const ElementId&) const = default;
};

struct Patch {
  Vec3 origin, edge1, edge2;  // point(u, v) = origin + u edge1 + v edge2
  Vec3 normal;                // unit, front side (cross(edge1, edge2) direction)
  float area = 0;
  uint32_t triangles[2] = {kNoIndex, kNoIndex};
  uint32_t material = 0;
  bool isQuad = false;     // (u, v) in [0,1]^2, else u, v >= 0, u + v <= 1
  bool diffuse = true;     // receives deposits (not mirror / glass)
  Rgb albedo{0.0f};        // area-averaged base colour (texture included)
  Rgb frontExitance{0.0f};  // emitted radiosity pi * L_e on the front side, W/m^2
  Rgb backExitance{0.0f};   // double-sided emitters only
};

// A region of one side of a patch, in the patch's parameter space:
// point(s, t) = o + s e1 + t e2, (s, t) in the unit square (quad) or triangle.
struct SurfaceElement {
  Vec2 o, e1, e2;
  float area = 0;
  uint32_t patch = 0;
  uint32_t parent = kNoIndex;
  uint32_t firstChild = kNoIndex;  // four consecutive children
  uint8_t level = 0;
  uint8_t backSide = 0;  // 1: the element holds light leaving the back face
  // 1: split because its children's irradiance differs (a shadow boundary): deposits that
  // reach this element continue into the child holding the hit.
  uint8_t gradientSplit = 0;
  // Whether geometry crosses or stands on the element (occluder_split.h): kOccluderUntested
  // until a deposit first reaches it, then kOccluderClear or kOccluderCrossed. Crossed
  // elements pass their deposits on to the child holding the hit. Not saved in solution files
  // (only the solve needs it).
  uint8_t occluderState = 0;
  bool isLeaf() const { return firstChild == kNoIndex; }
};

struct Cluster {
  uint32_t firstPatch = 0;  // range in ElementHierarchy::clusterPatchOrder
  uint32_t patchCount = 0;
  uint32_t parent = kNoIndex;
  uint32_t firstChild = kNoIndex;  // two consecutive children; kNoIndex for a leaf cluster
  float area = 0;          // front area of the member patches
  float albedoLuminance = 0;  // area-weighted mean albedo luminance of the members
};

class ElementHierarchy {
 public:
  ElementHierarchy() = default;
  // Builds patches (merging parallelogram pairs), their front root elements (element i is
  // the front root of patch i), back roots of double-sided emitters and the clusters. The
  // solver then sets the light-leak guards (pass1_hmcr/occluder_split.h).
  void build(const RenderScene& scene, bool useClusters);
  // Which clusters may receive (empty: all), and the rays traced to find out.
  void setLeakGuards(std::vector<uint8_t> clusterReceives, uint64_t rays);

  const std::vector<Patch>& patches() const { return patches_; }
  const std::vector<SurfaceElement>& elements() const { return elements_; }
  const std::vector<Cluster>& clusters() const { return clusters_; }
  uint32_t patchOfTriangle(uint32_t triangle) const { return triangleToPatch_[triangle]; }
  uint32_t clusterOfPatch(uint32_t patch) const { return patchCluster_.empty() ? kNoIndex : patchCluster_[patch]; }
  const std::vector<uint32_t>& clusterPatchOrder() const { return clusterPatchOrder_; }
  // False for a cluster whose member patches do not all see each other or that geometry
  // crosses (its irradiance would leak to members it cannot reach): deposits go further down.
  // True for every cluster of a hierarchy loaded from a file (never solved further).
  bool clusterMayReceive(uint32_t cluster) const { return clusterReceives_.empty() || clusterReceives_[cluster]; }
  // Rays traced for the light-leak guards.
  uint64_t leakGuardRays() const { return leakGuardRays_; }
  float totalDiffuseArea() const { return totalDiffuseArea_; }

  // Root element of a patch side, kNoIndex when that side was never needed.
  uint32_t rootOf(uint32_t patch, bool backSide) const {
    return backSide ? backRoots_[patch] : patch;
  }
  // The back root, created on demand. Returns its index.
  uint32_t ensureBackRoot(uint32_t patch);
  // Creates the four children of a leaf (equal areas). Returns the first child's index.
  uint32_t subdivide(uint32_t element);

  // Patch parameters (u, v) of a point on triangle `triangle` with barycentrics (b1, b2).
  Vec2 patchParameters(uint32_t triangle, float b1, float b2) const;
  // Descends from `root` to the leaf containing patch parameters uv.
  uint32_t leafContaining(uint32_t root, Vec2 uv) const;
  // Which child of `element` contains the local point (s, t); remaps (s, t) to the child.
  static int childContaining(bool isQuad, Vec2& st);
  // One level down without the arena: replaces the element parameters (o, e1, e2) by those
  // of the child containing st (which is remapped), exactly as subdivide() would make it.
  static void descendGeometry(bool isQuad, Vec2& st, Vec2& o, Vec2& e1, Vec2& e2);

  Vec3 elementPoint(uint32_t element, Vec2 st) const;  // world point at local (s, t)
  Vec3 elementNormal(uint32_t element) const;           // unit, facing the element's side
  Vec3 elementCentroid(uint32_t element) const;
  // World positions of the corners (3 for triangles, 4 for quads in the order
  // (0,0) (1,0) (1,1) (0,1)); returns the count.
  int elementCorners(uint32_t element, Vec3 corners[4]) const;

  size_t bytesUsed() const;

  // For the solution file.
  std::vector<Patch>& mutablePatches() { return patches_; }
  std::vector<SurfaceElement>& mutableElements() { return elements_; }
  std::vector<Cluster>& mutableClusters() { return clusters_; }
  std::vector<uint32_t>& mutableBackRoots() { return backRoots_; }
  const std::vector<uint32_t>& backRoots() const { return backRoots_; }
  // After loading patches and clusters from a file: triangle -> patch maps, membership.
  void rebuildTriangleMaps(const RenderScene& scene);
  void rebuildClusterMembership();
  std::vector<uint32_t>& mutableClusterPatchOrder() { return clusterPatchOrder_; }
  void setTotalDiffuseArea(float area) { totalDiffuseArea_ = area; }

 private:
  void buildPatches(const RenderScene& scene);
  void buildClusters();

  // Affine map from a triangle's barycentrics (b1, b2) to its patch parameters.
  struct TriangleUvMap {
    Vec2 q0, d1, d2;
  };

  std::vector<Patch> patches_;
  std::vector<SurfaceElement> elements_;
  std::vector<uint32_t> backRoots_;
  std::vector<Cluster> clusters_;
  std::vector<uint32_t> clusterPatchOrder_;
  std::vector<uint32_t> patchCluster_;  // leaf cluster of each diffuse patch
  std::vector<uint8_t> clusterReceives_;
  uint64_t leakGuardRays_ = 0;
  std::vector<uint32_t> triangleToPatch_;
  std::vector<TriangleUvMap> triangleUvMaps_;
  float totalDiffuseArea_ = 0;
};

}  // namespace twopass
