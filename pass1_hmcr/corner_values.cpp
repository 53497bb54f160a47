// Corner values for smooth shading (Pass1Solution::computeCornerValues): leaf corners are
// welded in world space, so neighbouring patches of one smooth surface (same material, same
// side, normals within a few degrees, sharing a vertex) share their corner values, and every
// hanging corner (inside a coarser leaf's edge, in the same patch or across a patch edge)
// takes that edge's interpolation. The interpolated value is then continuous across leaf
// and patch edges alike, except where the mesh itself has T-junctions.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "core/rng.h"
#include "pass1_hmcr/pass1_solution.h"

namespace twopass {
namespace {

// Cosine of the largest angle between neighbouring patch normals that still counts as one
// smooth surface: a flat wall's triangles agree to rounding, a finely tessellated curve
// turns by a degree or two per patch.
constexpr float kSmoothCosine = 0.9986f;  // 3 degrees

// Welds points closer than `tolerance` (per axis) that carry the same surface key, in the
// order they are inserted (one welder per surface, filled serially).
class PointWelder {
 public:
  explicit PointWelder(float tolerance) : tolerance_(tolerance), cell_(4 * tolerance) {}

  // The vertex at p on surface `surface`, or kNoIndex.
  uint32_t find(Vec3 p, uint32_t surface) const {
    const int64_t lo[3] = {cellOf(p.x - tolerance_), cellOf(p.y - tolerance_), cellOf(p.z - tolerance_)};
    const int64_t hi[3] = {cellOf(p.x + tolerance_), cellOf(p.y + tolerance_), cellOf(p.z + tolerance_)};
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          const auto it = heads_.find(key(x, y, z, surface));
          for (uint32_t v = it == heads_.end() ? kNoIndex : it->second; v != kNoIndex; v = next_[v])
            if (surfaces_[v] == surface && std::fabs(positions_[v].x - p.x) <= tolerance_ &&
                std::fabs(positions_[v].y - p.y) <= tolerance_ && std::fabs(positions_[v].z - p.z) <= tolerance_)
              return v;
        }
    return kNoIndex;
  }
  uint32_t insert(Vec3 p, uint32_t surface) {
    const uint32_t found = find(p, surface);
    if (found != kNoIndex) return found;
    const uint32_t v = uint32_t(positions_.size());
    positions_.push_back(p);
    surfaces_.push_back(surface);
    uint32_t& head = heads_.try_emplace(key(cellOf(p.x), cellOf(p.y), cellOf(p.z), surface), kNoIndex).first->second;
    next_.push_back(head);
    head = v;
    return v;
  }
  size_t size() const { return positions_.size(); }

 private:
  int64_t cellOf(float x) const { return int64_t(std::floor(double(x) / double(cell_))); }
  static uint64_t key(int64_t x, int64_t y, int64_t z, uint32_t surface) {
    return mix64(mix64(mix64(uint64_t(x) ^ 0x9e37'79b9'7f4a'7c15ull) ^ uint64_t(y)) ^ uint64_t(z)) ^ surface;
  }
  float tolerance_, cell_;
  std::unordered_map<uint64_t, uint32_t> heads_;
  std::vector<uint32_t> next_;
  std::vector<Vec3> positions_;
  std::vector<uint32_t> surfaces_;
};

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

// Smooth surface of each diffuse patch: union of neighbours that share a patch corner.
std::vector<uint32_t> smoothSurfaces(const ElementHierarchy& h, float tolerance) {
  const auto& patches = h.patches();
  std::vector<uint32_t> parent(patches.size());
  std::iota(parent.begin(), parent.end(), 0u);
  PointWelder corners(tolerance);
  std::vector<std::vector<uint32_t>> patchesAt;
  for (uint32_t p = 0; p < patches.size(); ++p) {
    const Patch& patch = patches[p];
    if (!patch.diffuse) continue;
    const Vec3 points[4] = {patch.origin, patch.origin + patch.edge1,
                            patch.isQuad ? patch.origin + patch.edge1 + patch.edge2 : patch.origin + patch.edge2,
                            patch.origin + patch.edge2};
    for (int k = 0; k < (patch.isQuad ? 4 : 3); ++k) {
      const uint32_t v = corners.insert(points[k], 0);
      if (v >= patchesAt.size()) patchesAt.resize(v + 1);
      for (uint32_t q : patchesAt[v])
        if (patches[q].material == patch.material && dot(patches[q].normal, patch.normal) >= kSmoothCosine)
          parent[findRoot(parent, q)] = findRoot(parent, p);
      patchesAt[v].push_back(p);
    }
  }
  for (uint32_t p = 0; p < patches.size(); ++p) parent[p] = findRoot(parent, p);
  return parent;
}

}  // namespace

CornerValues Pass1Solution::computeCornerValues() const {
  const auto& elements = hierarchy.elements();
  const auto& patches = hierarchy.patches();
  CornerValues out;
  out.offset.assign(elements.size(), kNoIndex);
  // Leaves of diffuse patches, coarse first (so an edge's hanging corners are fixed from the
  // coarsest leaf whose edge holds them), ties in element order.
  std::vector<uint32_t> leaves;
  Bounds3 bounds;
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && patches[elements[e].patch].diffuse) leaves.push_back(e);
  for (const Patch& p : patches) {
    bounds.extend(p.origin);
    bounds.extend(p.origin + p.edge1);
    bounds.extend(p.origin + p.edge2);
  }
  std::stable_sort(leaves.begin(), leaves.end(), [&](uint32_t a, uint32_t b) { return elements[a].area > elements[b].area; });
  uint32_t next = 0;
  for (uint32_t e : leaves) {
    out.offset[e] = next;
    next += 4;
  }
  out.radiosity.assign(next, Rgb(0.0f));
  out.irradiance.assign(next, Rgb(0.0f));
  if (leaves.empty()) return out;

  // Float rounding of world positions: a few ulps of the largest coordinate.
  float extent = 1e-3f;
  for (int axis = 0; axis < 3; ++axis)
    extent = std::max({extent, std::fabs(bounds.lower[axis]), std::fabs(bounds.upper[axis])});
  const float tolerance = 4e-6f * extent;
  const std::vector<uint32_t> surfaceOfPatch = smoothSurfaces(hierarchy, tolerance);
  auto surfaceOf = [&](uint32_t e) { return surfaceOfPatch[elements[e].patch] * 2 + elements[e].backSide; };

  // Surfaces are independent (nothing welds across them): each is processed on its own, in
  // parallel, its leaves coarse first, so the result does not depend on the thread count.
  std::stable_sort(leaves.begin(), leaves.end(), [&](uint32_t a, uint32_t b) { return surfaceOf(a) < surfaceOf(b); });
  std::vector<size_t> surfaceStarts;
  for (size_t i = 0; i < leaves.size(); ++i)
    if (i == 0 || surfaceOf(leaves[i]) != surfaceOf(leaves[i - 1])) surfaceStarts.push_back(i);
  surfaceStarts.push_back(leaves.size());
  struct Vertex {
    Rgb b{0.0f}, h{0.0f};
    double weight = 0;
  };
  auto processSurface = [&](size_t begin, size_t end) {
    const uint32_t surface = surfaceOf(leaves[begin]);
    PointWelder welder(tolerance);
    std::vector<uint32_t> cornerVertex(4 * (end - begin), kNoIndex);
    for (size_t i = begin; i < end; ++i) {
      Vec3 corners[4];
      const int count = hierarchy.elementCorners(leaves[i], corners);
      for (int k = 0; k < count; ++k) cornerVertex[4 * (i - begin) + size_t(k)] = welder.insert(corners[k], surface);
    }
    // Area-weighted average of the leaves touching each vertex.
    std::vector<Vertex> vertices(welder.size());
    for (size_t i = begin; i < end; ++i) {
      const uint32_t e = leaves[i];
      const Rgb b = reflectedRadiosityOf(ElementId::make(ElementKind::Surface, e)) * elements[e].area;
      const Rgb h = irradiance[e] * elements[e].area;
      const int count = patches[elements[e].patch].isQuad ? 4 : 3;
      for (int k = 0; k < count; ++k) {
        Vertex& v = vertices[cornerVertex[4 * (i - begin) + size_t(k)]];
        v.b += b;
        v.h += h;
        v.weight += elements[e].area;
      }
    }
    for (Vertex& v : vertices)
      if (v.weight > 0) {
        v.b /= float(v.weight);
        v.h /= float(v.weight);
      }
    // Hanging vertices take the interpolation along the coarser leaf's edge, recursively over
    // the halvings of that edge (subdivision halves edges, so they sit at its dyadic points).
    auto fixEdge = [&](auto&& self, Vec3 a, Vec3 b, uint32_t va, uint32_t vb, int depth) -> void {
      if (depth > 24) return;
      const Vec3 m = (a + b) * 0.5f;
      const uint32_t vm = welder.find(m, surface);
      // An edge shorter than the weld tolerance finds its own endpoint: nothing hangs there.
      if (vm == kNoIndex || vm == va || vm == vb) return;
      vertices[vm].b = (vertices[va].b + vertices[vb].b) * 0.5f;
      vertices[vm].h = (vertices[va].h + vertices[vb].h) * 0.5f;
      self(self, a, m, va, vm, depth + 1);
      self(self, m, b, vm, vb, depth + 1);
    };
    for (size_t i = begin; i < end; ++i) {
      Vec3 corners[4];
      const int count = hierarchy.elementCorners(leaves[i], corners);
      const uint32_t* ids = &cornerVertex[4 * (i - begin)];
      for (int k = 0; k < count; ++k) fixEdge(fixEdge, corners[k], corners[(k + 1) % count], ids[k], ids[(k + 1) % count], 0);
    }
    for (size_t i = begin; i < end; ++i) {
      const uint32_t e = leaves[i];
      const int count = patches[elements[e].patch].isQuad ? 4 : 3;
      for (int k = 0; k < count; ++k) {
        const Vertex& v = vertices[cornerVertex[4 * (i - begin) + size_t(k)]];
        out.radiosity[out.offset[e] + uint32_t(k)] = v.b;
        out.irradiance[out.offset[e] + uint32_t(k)] = v.h;
      }
    }
  };
  tbb::parallel_for(tbb::blocked_range<size_t>(0, surfaceStarts.size() - 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t s = r.begin(); s < r.end(); ++s) processSurface(surfaceStarts[s], surfaceStarts[s + 1]);
  });
  return out;
}

}  // namespace twopass
