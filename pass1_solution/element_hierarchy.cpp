#include "pass1_solution/element_hierarchy.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>

#include "core/rng.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

// The base colour averaged over a triangle, at one point per texel it covers (4 to 1024 points)
// of the R2 low-discrepancy sequence (Roberts 2018), which does not alias with a tiled pattern
// as a regular grid does (a 64 x 64 grid read a test checker 5% off). Four fixed points per
// triangle put the kitchen floor's albedo (one quad under a repeated checker) 4-6% high,
// enough to brighten the room's indirect light by about 1%.
Rgb textureAverage(const RenderScene& scene, uint32_t triangle, uint32_t material) {
  const TriangleGeometry& g = scene.description().geometry;
  const Material& m = scene.description().materials[material];
  const Texture& texture = scene.description().textures[size_t(m.baseColorTexture)];
  Vec2 uv[3] = {};
  if (!g.uvs.empty())
    for (size_t k = 0; k < 3; ++k) uv[k] = g.uvs[g.indices[3 * size_t(triangle) + k]];
  const Vec2 e1 = uv[1] - uv[0], e2 = uv[2] - uv[0];
  const double texels = 0.5 * std::fabs(double(e1.x) * e2.y - double(e1.y) * e2.x) * texture.width * texture.height;
  const int count = int(std::clamp(std::ceil(texels), 4.0, 1024.0));
  constexpr double kR2a = 0.7548776662466927, kR2b = 0.5698402909980532;  // 1 / plastic number, squared
  SurfacePoint point;
  point.triangle = triangle;
  point.material = material;
  Rgb sum{0.0f};
  for (int i = 0; i < count; ++i) {
    double a = 0.5 + kR2a * i, b = 0.5 + kR2b * i;
    a -= std::floor(a);
    b -= std::floor(b);
    // Fold the square onto the triangle (still uniform). RenderScene::sampleTrianglePoint's
    // low-distortion map was tried here: with R2 points it read the test checker 2.8% off.
    if (a + b > 1.0) {
      a = 1.0 - a;
      b = 1.0 - b;
    }
    point.uv = uv[0] + e1 * float(a) + e2 * float(b);
    sum += scene.baseColor(point);
  }
  return sum / float(count);
}

uint32_t floatBits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

// Welds vertices with bit-identical positions, so meshes that repeat vertices per face
// still expose their shared edges: welded[i] is the lowest index with i's position bits.
// One pass over a hash table in index order (the first index seen of a position is its
// lowest); a sort of the 1M-triangle country kitchen's vertices took 0.4 s.
std::vector<uint32_t> weldVertices(const std::vector<Vec3>& positions) {
  auto key = [&](uint32_t i) {
    const Vec3& p = positions[i];
    return std::array<uint32_t, 3>{floatBits(p.x), floatBits(p.y), floatBits(p.z)};
  };
  size_t tableSize = 16;
  while (tableSize < 2 * positions.size()) tableSize *= 2;
  const size_t mask = tableSize - 1;
  std::vector<uint32_t> table(tableSize, kNoIndex);
  std::vector<uint32_t> welded(positions.size());
  for (uint32_t i = 0; i < positions.size(); ++i) {
    const auto k = key(i);
    size_t slot = size_t(mix64(mix64((uint64_t(k[0]) << 32) | k[1]) ^ k[2])) & mask;
    while (table[slot] != kNoIndex && key(table[slot]) != k) slot = (slot + 1) & mask;
    if (table[slot] == kNoIndex) table[slot] = i;
    welded[i] = table[slot];
  }
  return welded;
}

// Solves point - origin = u e1 + v e2 in the least-squares sense (the point is on the plane).
Vec2 planeParameters(Vec3 point, Vec3 origin, Vec3 e1, Vec3 e2) {
  const Vec3 d = point - origin;
  const double a = dot(e1, e1), b = dot(e1, e2), c = dot(e2, e2);
  const double r1 = dot(e1, d), r2 = dot(e2, d);
  const double det = a * c - b * b;
  return {float((c * r1 - b * r2) / det), float((a * r2 - b * r1) / det)};
}

}  // namespace

void ElementHierarchy::build(const RenderScene& scene, bool useClusters) {
  buildPatches(scene);
  elements_.clear();
  elements_.reserve(patches_.size() * 5 / 4 + 16);
  backRoots_.assign(patches_.size(), kNoIndex);
  totalDiffuseArea_ = 0;
  for (uint32_t p = 0; p < patches_.size(); ++p) {
    SurfaceElement root;
    root.o = {0, 0};
    root.e1 = {1, 0};
    root.e2 = {0, 1};
    root.area = patches_[p].area;
    root.patch = p;
    elements_.push_back(root);
    if (patches_[p].diffuse) totalDiffuseArea_ += patches_[p].area;
  }
  for (uint32_t p = 0; p < patches_.size(); ++p)
    if (!isBlack(patches_[p].backExitance)) ensureBackRoot(p);
  clusters_.clear();
  clusterPatchOrder_.clear();
  patchCluster_.clear();
  clusterReceives_.clear();
  if (useClusters) buildClusters();
}

void ElementHierarchy::buildPatches(const RenderScene& scene) {
  const TriangleGeometry& g = scene.description().geometry;
  const size_t triangleCount = g.triangleCount();
  const std::vector<uint32_t> welded = weldVertices(g.positions);
  auto vertexOf = [&](size_t t, int k) { return welded[g.indices[3 * t + size_t(k)]]; };

  // Edges sorted by their welded endpoints: an interior edge appears exactly twice.
  struct EdgeEntry {
    uint64_t key;
    uint32_t triangle;
    uint8_t corner;  // the edge runs from corner to corner + 1
  };
  std::vector<EdgeEntry> edges;
  edges.reserve(triangleCount * 3);
  for (size_t t = 0; t < triangleCount; ++t)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = vertexOf(t, k), b = vertexOf(t, (k + 1) % 3);
      edges.push_back({(std::min(a, b) << 32) | std::max(a, b), uint32_t(t), uint8_t(k)});
    }
  // Only edges shared by exactly two entries link, symmetrically, so the order within an
  // equal key (ties of a degenerate triangle with itself included) cannot change the result.
  tbb::parallel_sort(edges.begin(), edges.end(), [](const EdgeEntry& x, const EdgeEntry& y) {
    return x.key != y.key ? x.key < y.key : x.triangle < y.triangle;
  });
  // neighbour[3t + k]: the unique other triangle on edge k of t (kNoIndex if not unique).
  std::vector<uint32_t> neighbour(triangleCount * 3, kNoIndex);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2) {
      neighbour[3 * size_t(edges[i].triangle) + edges[i].corner] = edges[i + 1].triangle;
      neighbour[3 * size_t(edges[i + 1].triangle) + edges[i + 1].corner] = edges[i].triangle;
    }
    i = j;
  }
  edges.clear();
  edges.shrink_to_fit();

  // Bit k of quadEdges[t]: edge k of t is the diagonal of a parallelogram with its neighbour
  // (a pure function of the geometry, so in parallel). Only the greedy pairing below, which
  // takes each triangle's first such edge whose neighbour is still free, is serial.
  auto position = [&](size_t t, int k) { return g.positions[g.indices[3 * t + size_t(k)]]; };
  std::vector<uint8_t> quadEdges(triangleCount, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, triangleCount, 4096), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t t = range.begin(); t < range.end(); ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t n = neighbour[3 * t + size_t(k)];
        if (n == kNoIndex || n == t || g.materialIds[n] != g.materialIds[t]) continue;
        if (dot(scene.triangleNormal(n), scene.triangleNormal(uint32_t(t))) < 0.99999f) continue;
        const Vec3 a = position(t, k), b = position(t, (k + 1) % 3), c = position(t, (k + 2) % 3);
        // The neighbour's vertex not on the shared edge.
        int opposite = -1;
        for (int m = 0; m < 3; ++m) {
          const uint32_t w = welded[g.indices[3 * size_t(n) + size_t(m)]];
          if (w != vertexOf(t, k) && w != vertexOf(t, (k + 1) % 3)) opposite = m;
        }
        if (opposite < 0) continue;
        const Vec3 d = g.positions[g.indices[3 * size_t(n) + size_t(opposite)]];
        const float size = std::max(length(a - b), std::max(length(c - a), length(c - b)));
        if (!(length(c + d - a - b) > 1e-5f * size)) quadEdges[t] |= uint8_t(1u << k);
      }
  });
  // Patches in order of their first triangle; diagonal[p]: the edge of it shared with the
  // second triangle, -1 for a single triangle.
  triangleToPatch_.assign(triangleCount, kNoIndex);
  std::vector<uint32_t> first;
  std::vector<int8_t> diagonal;
  first.reserve(triangleCount);
  diagonal.reserve(triangleCount);
  for (size_t t = 0; t < triangleCount; ++t) {
    if (triangleToPatch_[t] != kNoIndex) continue;
    const uint32_t index = uint32_t(first.size());
    int8_t edge = -1;
    for (int k = 0; k < 3 && edge < 0; ++k)
      if ((quadEdges[t] >> k & 1) && triangleToPatch_[neighbour[3 * t + size_t(k)]] == kNoIndex) {
        edge = int8_t(k);
        triangleToPatch_[neighbour[3 * t + size_t(k)]] = index;
      }
    triangleToPatch_[t] = index;
    first.push_back(uint32_t(t));
    diagonal.push_back(edge);
  }
  patches_.assign(first.size(), Patch{});
  // Each patch from its triangles alone; textures averaged over its footprint (textureAverage).
  tbb::parallel_for(tbb::blocked_range<size_t>(0, patches_.size(), 1024), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t p = range.begin(); p != range.end(); ++p) {
      Patch& patch = patches_[p];
      const size_t t = first[p];
      const int k = diagonal[p];
      patch.material = g.materialIds[t];
      patch.normal = scene.triangleNormal(uint32_t(t));
      patch.triangles[0] = uint32_t(t);
      if (k >= 0) {
        patch.isQuad = true;
        patch.triangles[1] = neighbour[3 * t + size_t(k)];
        const Vec3 a = position(t, k), b = position(t, (k + 1) % 3), c = position(t, (k + 2) % 3);
        patch.origin = c;
        patch.edge1 = a - c;
        patch.edge2 = b - c;
      } else {
        patch.origin = position(t, 0);
        patch.edge1 = position(t, 1) - patch.origin;
        patch.edge2 = position(t, 2) - patch.origin;
      }
      if (dot(cross(patch.edge1, patch.edge2), patch.normal) < 0) std::swap(patch.edge1, patch.edge2);
      patch.area = scene.triangleArea(uint32_t(t)) + (patch.isQuad ? scene.triangleArea(patch.triangles[1]) : 0.0f);
      const Material& material = scene.description().materials[patch.material];
      patch.diffuse = !material.isSpecular();
      if (material.isEmissive()) {
        patch.frontExitance = material.emission * kPi;
        if (material.doubleSided) patch.backExitance = patch.frontExitance;
      }
      if (!patch.diffuse) continue;
      patch.albedo = min(max(material.baseColor, Rgb(0.0f)), Rgb(1.0f));
      if (material.baseColorTexture < 0) continue;
      Rgb sum{0.0f};
      float weight = 0;
      for (uint32_t tri : patch.triangles) {
        if (tri == kNoIndex) continue;
        sum += textureAverage(scene, tri, patch.material) * scene.triangleArea(tri);
        weight += scene.triangleArea(tri);
      }
      patch.albedo = min(max(weight > 0 ? sum / weight : material.baseColor, Rgb(0.0f)), Rgb(1.0f));
    }
  });
  rebuildTriangleMaps(scene);
}

void ElementHierarchy::rebuildTriangleMaps(const RenderScene& scene) {
  const TriangleGeometry& g = scene.description().geometry;
  triangleUvMaps_.assign(g.triangleCount(), TriangleUvMap{});
  triangleToPatch_.assign(g.triangleCount(), kNoIndex);
  for (uint32_t p = 0; p < patches_.size(); ++p) {
    const Patch& patch = patches_[p];
    for (uint32_t tri : patch.triangles) {
      if (tri == kNoIndex) continue;
      triangleToPatch_[tri] = p;
      Vec2 q[3];
      for (int k = 0; k < 3; ++k)
        q[k] = planeParameters(g.positions[g.indices[3 * size_t(tri) + size_t(k)]], patch.origin, patch.edge1,
                               patch.edge2);
      triangleUvMaps_[tri] = {q[0], q[1] - q[0], q[2] - q[0]};
    }
  }
}

void ElementHierarchy::buildClusters() {
  std::vector<uint32_t> members;
  std::vector<Vec3> centroids(patches_.size());
  for (uint32_t p = 0; p < patches_.size(); ++p) {
    const Patch& patch = patches_[p];
    centroids[p] = patch.origin + (patch.edge1 + patch.edge2) * (patch.isQuad ? 0.5f : 1.0f / 3.0f);
    if (patch.diffuse) members.push_back(p);
  }
  if (members.empty()) return;
  clusterPatchOrder_ = members;
  patchCluster_.assign(patches_.size(), kNoIndex);
  clusters_.push_back(Cluster{0, uint32_t(members.size()), kNoIndex, kNoIndex, 0, 0});
  // Breadth-first median splits on the longest axis of the centroid bounds; leaves keep
  // up to four patches so a patch's cluster is a small neighbourhood. One level at a time:
  // its clusters split disjoint ranges of the order in parallel, then their children are
  // appended in cluster order, the arena a serial breadth-first loop makes.
  constexpr uint32_t kLeafSize = 4;
  for (uint32_t levelBegin = 0; levelBegin < clusters_.size();) {
    const uint32_t levelEnd = uint32_t(clusters_.size());
    tbb::parallel_for(tbb::blocked_range<uint32_t>(levelBegin, levelEnd), [&](const tbb::blocked_range<uint32_t>& range) {
      for (uint32_t c = range.begin(); c < range.end(); ++c) {
        const uint32_t first = clusters_[c].firstPatch, count = clusters_[c].patchCount;
        if (count <= kLeafSize) continue;
        Bounds3 bounds;
        for (uint32_t i = first; i < first + count; ++i) bounds.extend(centroids[clusterPatchOrder_[i]]);
        const Vec3 extent = bounds.diagonal();
        const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
        auto begin = clusterPatchOrder_.begin() + first;
        std::nth_element(begin, begin + count / 2, begin + count, [&](uint32_t a, uint32_t b) {
          const float ca = centroids[a][axis], cb = centroids[b][axis];
          return ca != cb ? ca < cb : a < b;
        });
      }
    });
    for (uint32_t c = levelBegin; c < levelEnd; ++c) {
      const uint32_t first = clusters_[c].firstPatch, count = clusters_[c].patchCount, half = count / 2;
      if (count <= kLeafSize) continue;
      clusters_[c].firstChild = uint32_t(clusters_.size());
      clusters_.push_back(Cluster{first, half, c, kNoIndex, 0, 0});
      clusters_.push_back(Cluster{first + half, count - half, c, kNoIndex, 0, 0});
    }
    levelBegin = levelEnd;
  }
  // Areas and albedos bottom-up (children always follow their parent).
  for (uint32_t c = uint32_t(clusters_.size()); c-- > 0;) {
    Cluster& cluster = clusters_[c];
    if (cluster.firstChild == kNoIndex) {
      double area = 0, albedo = 0;
      for (uint32_t i = cluster.firstPatch; i < cluster.firstPatch + cluster.patchCount; ++i) {
        const Patch& patch = patches_[clusterPatchOrder_[i]];
        area += patch.area;
        albedo += patch.area * luminance(patch.albedo);
        patchCluster_[clusterPatchOrder_[i]] = c;
      }
      cluster.area = float(area);
      cluster.albedoLuminance = area > 0 ? float(albedo / area) : 0.0f;
    } else {
      const Cluster& a = clusters_[cluster.firstChild];
      const Cluster& b = clusters_[cluster.firstChild + 1];
      cluster.area = a.area + b.area;
      cluster.albedoLuminance =
          cluster.area > 0 ? (a.area * a.albedoLuminance + b.area * b.albedoLuminance) / cluster.area : 0.0f;
    }
  }
}

void ElementHierarchy::setLeakGuards(std::vector<uint8_t> clusterReceives, uint64_t rays) {
  clusterReceives_ = std::move(clusterReceives);
  leakGuardRays_ = rays;
}

void ElementHierarchy::rebuildClusterMembership() {
  patchCluster_.assign(patches_.size(), kNoIndex);
  for (uint32_t c = 0; c < clusters_.size(); ++c)
    if (clusters_[c].firstChild == kNoIndex)
      for (uint32_t i = clusters_[c].firstPatch; i < clusters_[c].firstPatch + clusters_[c].patchCount; ++i)
        patchCluster_[clusterPatchOrder_[i]] = c;
}

uint32_t ElementHierarchy::ensureBackRoot(uint32_t patch) {
  if (backRoots_[patch] != kNoIndex) return backRoots_[patch];
  SurfaceElement root;
  root.o = {0, 0};
  root.e1 = {1, 0};
  root.e2 = {0, 1};
  root.area = patches_[patch].area;
  root.patch = patch;
  root.backSide = 1;
  backRoots_[patch] = uint32_t(elements_.size());
  elements_.push_back(root);
  return backRoots_[patch];
}

uint32_t ElementHierarchy::subdivide(uint32_t element) {
  const SurfaceElement parent = elements_[element];
  const bool isQuad = patches_[parent.patch].isQuad;
  const uint32_t first = uint32_t(elements_.size());
  const Vec2 h1 = parent.e1 * 0.5f, h2 = parent.e2 * 0.5f;
  Vec2 origins[4];
  Vec2 e1s[4] = {h1, h1, h1, h1}, e2s[4] = {h2, h2, h2, h2};
  if (isQuad) {
    // Child index = (s >= 0.5) + 2 (t >= 0.5).
    origins[0] = parent.o;
    origins[1] = parent.o + h1;
    origins[2] = parent.o + h2;
    origins[3] = parent.o + h1 + h2;
  } else {
    // Three corner triangles and the inverted middle one.
    origins[0] = parent.o;
    origins[1] = parent.o + h1;
    origins[2] = parent.o + h2;
    origins[3] = parent.o + h1 + h2;
    e1s[3] = h1 * -1.0f;
    e2s[3] = h2 * -1.0f;
  }
  for (int k = 0; k < 4; ++k) {
    SurfaceElement child;
    child.o = origins[k];
    child.e1 = e1s[k];
    child.e2 = e2s[k];
    child.area = parent.area * 0.25f;
    child.patch = parent.patch;
    child.parent = element;
    child.level = uint8_t(parent.level + 1);
    child.backSide = parent.backSide;
    elements_.push_back(child);
  }
  elements_[element].firstChild = first;
  return first;
}

int ElementHierarchy::childContaining(bool isQuad, Vec2& st) {
  if (isQuad) {
    const int i = st.x >= 0.5f ? 1 : 0, j = st.y >= 0.5f ? 1 : 0;
    st = {std::min(1.0f, 2 * st.x - float(i)), std::min(1.0f, 2 * st.y - float(j))};
    return i + 2 * j;
  }
  if (st.x >= 0.5f) { st = {std::min(1.0f, 2 * st.x - 1), 2 * st.y}; return 1; }
  if (st.y >= 0.5f) { st = {2 * st.x, std::min(1.0f, 2 * st.y - 1)}; return 2; }
  if (st.x + st.y <= 0.5f) { st = {2 * st.x, 2 * st.y}; return 0; }
  st = {1 - 2 * st.x, 1 - 2 * st.y};
  return 3;
}

void ElementHierarchy::descendGeometry(bool isQuad, Vec2& st, Vec2& o, Vec2& e1, Vec2& e2) {
  const int child = childContaining(isQuad, st);
  const Vec2 h1 = e1 * 0.5f, h2 = e2 * 0.5f;
  switch (child) {
    case 0: break;
    case 1: o = o + h1; break;
    case 2: o = o + h2; break;
    default: o = o + h1 + h2; break;
  }
  if (!isQuad && child == 3) {
    e1 = h1 * -1.0f;
    e2 = h2 * -1.0f;
  } else {
    e1 = h1;
    e2 = h2;
  }
}

Vec2 ElementHierarchy::patchParameters(uint32_t triangle, float b1, float b2) const {
  const TriangleUvMap& m = triangleUvMaps_[triangle];
  Vec2 uv = m.q0 + m.d1 * b1 + m.d2 * b2;
  uv = {std::clamp(uv.x, 0.0f, 1.0f), std::clamp(uv.y, 0.0f, 1.0f)};
  const Patch& patch = patches_[triangleToPatch_[triangle]];
  if (!patch.isQuad && uv.x + uv.y > 1.0f) {
    const float s = uv.x + uv.y;
    uv = {uv.x / s, uv.y / s};
  }
  return uv;
}

uint32_t ElementHierarchy::leafContaining(uint32_t root, Vec2 uv) const {
  uint32_t e = root;
  const bool isQuad = patches_[elements_[root].patch].isQuad;
  Vec2 st = uv;  // the root's local coordinates are the patch parameters
  while (!elements_[e].isLeaf()) e = elements_[e].firstChild + uint32_t(childContaining(isQuad, st));
  return e;
}

Vec3 ElementHierarchy::elementPoint(uint32_t element, Vec2 st) const {
  const SurfaceElement& e = elements_[element];
  const Patch& p = patches_[e.patch];
  const Vec2 uv = e.o + e.e1 * st.x + e.e2 * st.y;
  return p.origin + p.edge1 * uv.x + p.edge2 * uv.y;
}

Vec3 ElementHierarchy::elementNormal(uint32_t element) const {
  const SurfaceElement& e = elements_[element];
  const Vec3 n = patches_[e.patch].normal;
  return e.backSide ? -n : n;
}

Vec3 ElementHierarchy::elementCentroid(uint32_t element) const {
  const bool isQuad = patches_[elements_[element].patch].isQuad;
  return elementPoint(element, isQuad ? Vec2{0.5f, 0.5f} : Vec2{1.0f / 3, 1.0f / 3});
}

int ElementHierarchy::elementCorners(uint32_t element, Vec3 corners[4]) const {
  const bool isQuad = patches_[elements_[element].patch].isQuad;
  corners[0] = elementPoint(element, {0, 0});
  corners[1] = elementPoint(element, {1, 0});
  if (isQuad) {
    corners[2] = elementPoint(element, {1, 1});
    corners[3] = elementPoint(element, {0, 1});
    return 4;
  }
  corners[2] = elementPoint(element, {0, 1});
  return 3;
}

size_t ElementHierarchy::bytesUsed() const {
  return patches_.capacity() * sizeof(Patch) + elements_.capacity() * sizeof(SurfaceElement) +
         backRoots_.capacity() * 4 + clusters_.capacity() * sizeof(Cluster) + clusterPatchOrder_.capacity() * 4 +
         patchCluster_.capacity() * 4 + triangleToPatch_.capacity() * 4 +
         triangleUvMaps_.capacity() * sizeof(TriangleUvMap);
}

}  // namespace twopass
