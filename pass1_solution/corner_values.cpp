// Corner values for smooth shading (Pass1Solution::computeCornerValues). Leaf corners are
// welded in world space per smooth surface (diffuse patches of one material and side whose
// normals agree to a few degrees, joined through shared corners). A welded vertex is free
// (the area-weighted average of the leaves touching it) unless it lies strictly inside a
// leaf edge: then it hangs, and takes the linear interpolation along the longest such
// edge. Every leaf interpolates its corners linearly along its edges, so with every hanging
// vertex on the line between its edge's ends the field is continuous across all leaf edges:
// T-junctions between levels inside a patch, leaves of neighbouring patches meeting along a
// shared edge, and mesh T-junctions (a patch corner inside a neighbour's edge, at any ratio).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/rng.h"
#include "pass1_solution/pass1_solution.h"
#include "pass1_solution/point_welder.h"

namespace twopass {
namespace {

using welding::CellMap;
using welding::cellKey;
using welding::PointWelder;

// Cosine of the largest angle between neighbouring patch normals that still counts as one
// smooth surface: a flat wall's triangles agree to rounding, a finely tessellated curve
// turns by a degree or two per patch.
constexpr float kSmoothCosine = 0.9986f;  // 3 degrees

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

int patchCorners(const Patch& patch, Vec3 points[4]) {
  points[0] = patch.origin;
  points[1] = patch.origin + patch.edge1;
  if (!patch.isQuad) {
    points[2] = patch.origin + patch.edge2;
    return 3;
  }
  points[2] = patch.origin + patch.edge1 + patch.edge2;
  points[3] = patch.origin + patch.edge2;
  return 4;
}

// Smooth surface of each diffuse patch: union of neighbours that share a patch corner
// (welded within the tolerance), have the same material and normals that agree. Serial:
// one welder lookup per corner.
std::vector<uint32_t> smoothSurfaces(const ElementHierarchy& h, float tolerance) {
  const auto& patches = h.patches();
  std::vector<uint32_t> parent(patches.size());
  std::iota(parent.begin(), parent.end(), 0u);
  PointWelder corners(tolerance, 3 * patches.size());
  // Patches at each welded corner, as a linked list through the (patch, corner) slots.
  std::vector<uint32_t> firstAt, nextSlot(4 * patches.size(), kNoIndex);
  for (uint32_t p = 0; p < patches.size(); ++p) {
    const Patch& patch = patches[p];
    if (!patch.diffuse) continue;
    Vec3 points[4];
    const int count = patchCorners(patch, points);
    for (int k = 0; k < count; ++k) {
      const uint32_t v = corners.insert(points[k]);
      if (v >= firstAt.size()) firstAt.resize(v + 1, kNoIndex);
      for (uint32_t slot = firstAt[v]; slot != kNoIndex; slot = nextSlot[slot]) {
        const uint32_t q = slot / 4;
        if (patches[q].material == patch.material && dot(patches[q].normal, patch.normal) >= kSmoothCosine)
          parent[findRoot(parent, q)] = findRoot(parent, p);
      }
      nextSlot[4 * p + uint32_t(k)] = firstAt[v];
      firstAt[v] = 4 * p + uint32_t(k);
    }
  }
  for (uint32_t p = 0; p < patches.size(); ++p) parent[p] = findRoot(parent, p);
  return parent;
}

// A hanging vertex's interpolation: value = (1 - t) value(a) + t value(b), from the longest
// leaf edge (a, b) holding it strictly inside.
struct Hanging {
  uint32_t a = kNoIndex, b = kNoIndex;
  float t = 0;
  float length = 0;  // of the edge; 0 while the vertex is free
};

float largestDifference(Rgb x, Rgb y) {
  return std::max({std::fabs(x.x - y.x), std::fabs(x.y - y.y), std::fabs(x.z - y.z)});
}

struct VertexValue {
  Rgb b{0.0f}, h{0.0f};
  double weight = 0;
};

// Everything one surface needs; `leaves` its leaves in element order.
class SurfaceCorners {
 public:
  SurfaceCorners(const Pass1Solution& s, std::span<const uint32_t> leaves, float tolerance)
      : s_(s), leaves_(leaves), tolerance_(tolerance), welder_(tolerance, 2 * leaves.size() + 4) {}

  void compute(CornerValues& out);

 private:
  void weld();
  void averageLeaves();
  void hangAlongLeafEdges();
  void hangAlongPatchBorders();
  void offer(uint32_t v, uint32_t a, uint32_t b, float t, float length) {
    if (v == a || v == b || length <= hanging_[v].length) return;
    hanging_[v] = {a, b, t, length};
  }
  void solveHanging();
  void keepSurfaceEnergy();

  const Pass1Solution& s_;
  std::span<const uint32_t> leaves_;
  float tolerance_;
  PointWelder welder_;
  std::vector<uint32_t> cornerVertex_;  // 4 per leaf
  std::vector<VertexValue> values_;
  std::vector<Hanging> hanging_;
};

void SurfaceCorners::weld() {
  cornerVertex_.assign(4 * leaves_.size(), kNoIndex);
  for (size_t i = 0; i < leaves_.size(); ++i) {
    Vec3 corners[4];
    const int count = s_.hierarchy.elementCorners(leaves_[i], corners);
    for (int k = 0; k < count; ++k) cornerVertex_[4 * i + size_t(k)] = welder_.insert(corners[k]);
  }
  values_.assign(welder_.size(), VertexValue{});
  hanging_.assign(welder_.size(), Hanging{});
}

void SurfaceCorners::averageLeaves() {
  const auto& elements = s_.hierarchy.elements();
  for (size_t i = 0; i < leaves_.size(); ++i) {
    const uint32_t e = leaves_[i];
    const float area = elements[e].area;
    const Rgb b = s_.reflectedRadiosityOf(ElementId::make(ElementKind::Surface, e)) * area;
    const Rgb h = s_.irradiance[e] * area;
    for (int k = 0; k < 4 && cornerVertex_[4 * i + size_t(k)] != kNoIndex; ++k) {
      VertexValue& v = values_[cornerVertex_[4 * i + size_t(k)]];
      v.b += b;
      v.h += h;
      v.weight += area;
    }
  }
  for (VertexValue& v : values_)
    if (v.weight > 0) {
      v.b /= float(v.weight);
      v.h /= float(v.weight);
    }
}

// Subdivision halves edges, so a finer neighbour's corners sit at the dyadic points of an
// edge (its own patch, or a neighbour patch meeting it along the whole edge).
void SurfaceCorners::hangAlongLeafEdges() {
  // (a, b): the piece searched, with its welded ends (ia, ib); (va, vb): the whole edge.
  auto descend = [&](auto&& self, Vec3 a, Vec3 b, uint32_t ia, uint32_t ib, float ta, float tb, uint32_t va,
                     uint32_t vb, float length, int depth) -> void {
    if (depth > 24) return;
    const Vec3 m = (a + b) * 0.5f;
    const float tm = 0.5f * (ta + tb);
    const uint32_t vm = welder_.find(m);
    // A piece shorter than the weld tolerance finds its own end: nothing hangs there.
    if (vm == kNoIndex || vm == ia || vm == ib) return;
    offer(vm, va, vb, tm, length);
    self(self, a, m, ia, vm, ta, tm, va, vb, length, depth + 1);
    self(self, m, b, vm, ib, tm, tb, va, vb, length, depth + 1);
  };
  for (size_t i = 0; i < leaves_.size(); ++i) {
    Vec3 corners[4];
    const int count = s_.hierarchy.elementCorners(leaves_[i], corners);
    const uint32_t* ids = &cornerVertex_[4 * i];
    for (int k = 0; k < count; ++k) {
      const Vec3 a = corners[k], b = corners[(k + 1) % count];
      const uint32_t ia = ids[k], ib = ids[(k + 1) % count];
      descend(descend, a, b, ia, ib, 0.0f, 1.0f, ia, ib, length(b - a), 0);
    }
  }
}

// Mesh T-junctions: patch edges not shared whole by another patch of the surface (a border
// of the surface, or an edge holding a neighbour's corner at any ratio). Every leaf vertex
// on such an edge is tested against the leaf edges lying along such edges.
void SurfaceCorners::hangAlongPatchBorders() {
  const auto& elements = s_.hierarchy.elements();
  const auto& patches = s_.hierarchy.patches();
  // Patch corners are leaf corners (the leaves at a patch's corners), so they are welded.
  struct PatchEdge {
    uint64_t key;  // the two welded corners, smaller first
    uint32_t patch;
    uint8_t side;
  };
  std::vector<PatchEdge> edges;
  std::vector<uint32_t> patchList;
  for (uint32_t e : leaves_)
    if (patchList.empty() || patchList.back() != elements[e].patch) patchList.push_back(elements[e].patch);
  std::sort(patchList.begin(), patchList.end());
  patchList.erase(std::unique(patchList.begin(), patchList.end()), patchList.end());
  if (patchList.size() < 2) return;  // a lone patch has no neighbour to meet
  for (uint32_t p : patchList) {
    Vec3 points[4];
    const int count = patchCorners(patches[p], points);
    uint32_t ids[4];
    for (int k = 0; k < count; ++k) ids[k] = welder_.find(points[k]);
    for (int k = 0; k < count; ++k) {
      const uint32_t a = ids[k], b = ids[(k + 1) % count];
      if (a == kNoIndex || b == kNoIndex) continue;
      edges.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), p, uint8_t(k)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const PatchEdge& x, const PatchEdge& y) {
    return x.key != y.key ? x.key < y.key : x.patch != y.patch ? x.patch < y.patch : x.side < y.side;
  });
  // Unshared patch sides, as sorted (patch, side) pairs.
  std::vector<std::pair<uint32_t, uint8_t>> unshared;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 1) unshared.push_back({edges[i].patch, edges[i].side});
    i = j;
  }
  if (unshared.empty()) return;
  std::sort(unshared.begin(), unshared.end());
  auto isUnshared = [&](uint32_t patch, int side) {
    return std::binary_search(unshared.begin(), unshared.end(), std::pair<uint32_t, uint8_t>(patch, uint8_t(side)));
  };
  // Leaf edges along unshared patch sides (in parameter space: dyadic, so exact).
  struct Segment {
    uint32_t a, b;
  };
  std::vector<Segment> segments;
  double totalLength = 0;
  for (size_t i = 0; i < leaves_.size(); ++i) {
    const SurfaceElement& leaf = elements[leaves_[i]];
    const bool isQuad = patches[leaf.patch].isQuad;
    const Vec2 uv[4] = {leaf.o, leaf.o + leaf.e1, isQuad ? leaf.o + leaf.e1 + leaf.e2 : leaf.o + leaf.e2, leaf.o + leaf.e2};
    const int count = isQuad ? 4 : 3;
    for (int k = 0; k < count; ++k) {
      const Vec2 p = uv[k], q = uv[(k + 1) % count];
      int side = -1;
      if (p.y == 0 && q.y == 0) side = 0;
      else if (isQuad && p.x == 1 && q.x == 1) side = 1;
      else if (isQuad && p.y == 1 && q.y == 1) side = 2;
      else if (p.x == 0 && q.x == 0) side = isQuad ? 3 : 2;
      else if (!isQuad && p.x + p.y == 1 && q.x + q.y == 1) side = 1;
      if (side < 0 || !isUnshared(leaf.patch, side)) continue;
      const uint32_t a = cornerVertex_[4 * i + size_t(k)], b = cornerVertex_[4 * i + size_t((k + 1) % count)];
      if (a == b) continue;
      segments.push_back({a, b});
      totalLength += length(welder_.position(b) - welder_.position(a));
    }
  }
  if (segments.empty()) return;
  // Segments registered in the cells of points spaced half a cell along them; a vertex on a
  // segment is then within a quarter cell (plus the tolerance) of a registered cell.
  const float cell = std::max(float(totalLength / double(segments.size())), 64 * tolerance_);
  auto cellOf = [&](float x) { return int64_t(std::floor(double(x) / double(cell))); };
  CellMap heads(4 * segments.size());
  std::vector<std::pair<uint32_t, uint32_t>> entries;  // (segment, next)
  for (uint32_t k = 0; k < segments.size(); ++k) {
    const Vec3 a = welder_.position(segments[k].a), b = welder_.position(segments[k].b);
    const int steps = 1 + int(std::ceil(2.0f * length(b - a) / cell));
    uint64_t lastKey = 0;
    for (int j = 0; j <= steps; ++j) {
      const Vec3 p = a + (b - a) * (float(j) / float(steps));
      const uint64_t key = cellKey(cellOf(p.x), cellOf(p.y), cellOf(p.z));
      if (j > 0 && key == lastKey) continue;
      lastKey = key;
      uint32_t& head = heads.at(key);
      entries.push_back({k, head});
      head = uint32_t(entries.size() - 1);
    }
  }
  const float reach = 0.25f * cell + tolerance_;
  std::vector<uint32_t> onBorder;
  for (const Segment& g : segments) onBorder.push_back(g.a), onBorder.push_back(g.b);
  std::sort(onBorder.begin(), onBorder.end());
  onBorder.erase(std::unique(onBorder.begin(), onBorder.end()), onBorder.end());
  for (uint32_t v : onBorder) {
    const Vec3 p = welder_.position(v);
    const int64_t lo[3] = {cellOf(p.x - reach), cellOf(p.y - reach), cellOf(p.z - reach)};
    const int64_t hi[3] = {cellOf(p.x + reach), cellOf(p.y + reach), cellOf(p.z + reach)};
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z)
          for (uint32_t i = heads.find(cellKey(x, y, z)); i != kNoIndex; i = entries[i].second) {
            const Segment& g = segments[entries[i].first];
            if (g.a == v || g.b == v) continue;
            const Vec3 a = welder_.position(g.a), d = welder_.position(g.b) - a;
            const float len2 = dot(d, d);
            const float t = dot(p - a, d) / len2;
            const float len = std::sqrt(len2);
            // Strictly inside (not within the tolerance of an end) and on the line.
            if (t * len <= tolerance_ || (1 - t) * len <= tolerance_) continue;
            if (length(a + d * t - p) > tolerance_) continue;
            offer(v, g.a, g.b, t, len);
          }
  }
}

void SurfaceCorners::solveHanging() {
  std::vector<uint32_t> order;
  for (uint32_t v = 0; v < hanging_.size(); ++v)
    if (hanging_[v].length > 0) order.push_back(v);
  if (order.empty()) return;
  // Longest edges first, so a nested chain settles in one sweep; partial overlaps of
  // collinear edges (mesh T-junctions) form cycles that converge geometrically.
  std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
    return hanging_[x].length != hanging_[y].length ? hanging_[x].length > hanging_[y].length : x < y;
  });
  float scale = 0;
  for (const VertexValue& v : values_) scale = std::max({scale, maxComponent(v.b), maxComponent(v.h)});
  for (int sweep = 0; sweep < 200; ++sweep) {
    float change = 0;
    for (uint32_t v : order) {
      const Hanging& g = hanging_[v];
      const Rgb b = values_[g.a].b * (1 - g.t) + values_[g.b].b * g.t;
      const Rgb h = values_[g.a].h * (1 - g.t) + values_[g.b].h * g.t;
      change = std::max({change, largestDifference(b, values_[v].b), largestDifference(h, values_[v].h)});
      values_[v].b = b;
      values_[v].h = h;
    }
    if (!(change > 1e-7f * scale)) break;
  }
}

// A leaf's interpolation averages its corners, not its own value, and the corners came out
// darker than the flat values where light varies fast (the kitchen's first-pass image:
// mean relative bias -0.54% smooth, -0.33% flat). One factor per surface and channel gives
// the surface back its energy (the area integral of the flat values) without breaking
// continuity, since every corner of the surface scales alike.
void SurfaceCorners::keepSurfaceEnergy() {
  const auto& elements = s_.hierarchy.elements();
  double flatB[3] = {}, smoothB[3] = {}, flatH[3] = {}, smoothH[3] = {};
  for (size_t i = 0; i < leaves_.size(); ++i) {
    const uint32_t e = leaves_[i];
    const double area = elements[e].area;
    Rgb meanB(0.0f), meanH(0.0f);
    int count = 0;
    for (; count < 4 && cornerVertex_[4 * i + size_t(count)] != kNoIndex; ++count) {
      meanB += values_[cornerVertex_[4 * i + size_t(count)]].b;
      meanH += values_[cornerVertex_[4 * i + size_t(count)]].h;
    }
    if (count == 0) continue;
    const Rgb b = s_.reflectedRadiosityOf(ElementId::make(ElementKind::Surface, e));
    const Rgb h = s_.irradiance[e];
    for (int c = 0; c < 3; ++c) {
      flatB[c] += double(b[c]) * area;
      smoothB[c] += double(meanB[c]) / count * area;
      flatH[c] += double(h[c]) * area;
      smoothH[c] += double(meanH[c]) / count * area;
    }
  }
  auto ratio = [](double flat, double smooth) {
    const double r = flat / smooth;
    return smooth > 0 && std::isfinite(r) ? float(r) : 1.0f;
  };
  const Rgb scaleB(ratio(flatB[0], smoothB[0]), ratio(flatB[1], smoothB[1]), ratio(flatB[2], smoothB[2]));
  const Rgb scaleH(ratio(flatH[0], smoothH[0]), ratio(flatH[1], smoothH[1]), ratio(flatH[2], smoothH[2]));
  for (VertexValue& v : values_) {
    v.b *= scaleB;
    v.h *= scaleH;
  }
}

void SurfaceCorners::compute(CornerValues& out) {
  weld();
  averageLeaves();
  hangAlongLeafEdges();
  hangAlongPatchBorders();
  solveHanging();
  keepSurfaceEnergy();
  for (size_t i = 0; i < leaves_.size(); ++i) {
    const uint32_t slot = out.offset[leaves_[i]];
    for (int k = 0; k < 4 && cornerVertex_[4 * i + size_t(k)] != kNoIndex; ++k) {
      const VertexValue& v = values_[cornerVertex_[4 * i + size_t(k)]];
      out.radiosity[slot + uint32_t(k)] = v.b;
      out.irradiance[slot + uint32_t(k)] = v.h;
    }
  }
}

}  // namespace

CornerValues Pass1Solution::computeCornerValues() const {
  const auto& elements = hierarchy.elements();
  const auto& patches = hierarchy.patches();
  CornerValues out;
  out.offset.assign(elements.size(), kNoIndex);
  std::vector<uint32_t> leaves;
  uint32_t slots = 0;  // 3 per triangle leaf, 4 per quad leaf
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && patches[elements[e].patch].diffuse) {
      out.offset[e] = slots;
      slots += patches[elements[e].patch].isQuad ? 4 : 3;
      leaves.push_back(e);
    }
  out.radiosity.assign(slots, Rgb(0.0f));
  out.irradiance.assign(slots, Rgb(0.0f));
  if (leaves.empty()) return out;

  // Float rounding of world positions: a few ulps of the largest coordinate.
  Bounds3 bounds;
  for (const Patch& p : patches) {
    bounds.extend(p.origin);
    bounds.extend(p.origin + p.edge1);
    bounds.extend(p.origin + p.edge2);
  }
  float extent = 1e-3f;
  for (int axis = 0; axis < 3; ++axis)
    extent = std::max({extent, std::fabs(bounds.lower[axis]), std::fabs(bounds.upper[axis])});
  const float tolerance = 4e-6f * extent;
  const std::vector<uint32_t> surfaceOfPatch = smoothSurfaces(hierarchy, tolerance);

  // Leaves grouped by surface side (counting sort, element order inside a group). Nothing
  // welds across groups, so each is processed on its own, in parallel, and the result does
  // not depend on the thread count.
  std::vector<uint32_t> groupOf(leaves.size()), groupStart(2 * patches.size() + 1, 0);
  for (size_t i = 0; i < leaves.size(); ++i) {
    const SurfaceElement& e = elements[leaves[i]];
    groupOf[i] = surfaceOfPatch[e.patch] * 2 + e.backSide;
    ++groupStart[groupOf[i] + 1];
  }
  std::partial_sum(groupStart.begin(), groupStart.end(), groupStart.begin());
  std::vector<uint32_t> grouped(leaves.size());
  {
    std::vector<uint32_t> fill(groupStart.begin(), groupStart.end() - 1);
    for (size_t i = 0; i < leaves.size(); ++i) grouped[fill[groupOf[i]]++] = leaves[i];
  }
  std::vector<uint32_t> groups;  // non-empty, largest first so big ones start early
  for (uint32_t g = 0; g + 1 < groupStart.size(); ++g)
    if (groupStart[g + 1] > groupStart[g]) groups.push_back(g);
  std::stable_sort(groups.begin(), groups.end(), [&](uint32_t a, uint32_t b) {
    return groupStart[a + 1] - groupStart[a] > groupStart[b + 1] - groupStart[b];
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, groups.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const uint32_t g = groups[i];
      SurfaceCorners surface(*this, std::span<const uint32_t>(grouped).subspan(groupStart[g], groupStart[g + 1] - groupStart[g]),
                             tolerance);
      surface.compute(out);
    }
  });
  return out;
}

}  // namespace twopass
