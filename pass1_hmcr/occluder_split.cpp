#include "pass1_hmcr/occluder_split.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "pass1_solution/element_hierarchy.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

// Spacing of floats at the magnitude of p: offsets below a few dozen of these are lost in
// rounding, whatever the element size.
float floatSpacing(Vec3 p) {
  const float magnitude = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z), 1.0f / 32.0f});
  return std::nextafter(magnitude, kInfinity) - magnitude;
}

// How far a test ray runs above the surface: a ten-thousandth of the region's size, so the
// test sees what stands on the region rather than what hovers near it, and never fewer than
// 64 float spacings, so the ray cannot graze the region's own plane.
float liftFor(float size, Vec3 at) { return std::max(1e-4f * size, 64.0f * floatSpacing(at)); }

// A segment from a to b that stops short of b by a thousandth of its length (at least 64
// float spacings): a wall standing on the region's outer edge (the room's walls around a
// floor patch) must not count as crossing it.
bool segmentBlocked(const RenderScene& scene, Vec3 a, Vec3 b) {
  const Vec3 d = b - a;
  const float len = length(d);
  if (!(len > 0)) return false;
  const float margin = std::max(1e-3f, 64.0f * floatSpacing(b) / len);
  return scene.occluded(Ray{a, d, 1.0f - margin});
}

}  // namespace

bool regionCrossedByGeometry(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t patch,
                             Vec3 sideNormal, Vec2 o, Vec2 e1, Vec2 e2, uint64_t* rays) {
  const Patch& p = hierarchy.patches()[patch];
  auto world = [&](Vec2 st) {
    const Vec2 uv = o + e1 * st.x + e2 * st.y;
    return p.origin + p.edge1 * uv.x + p.edge2 * uv.y;
  };
  // Corners first (a wall crossing the region separates some corner from the centroid),
  // then edge midpoints (walls ending inside the region, objects standing near an edge).
  static constexpr Vec2 kQuadPoints[8] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5f, 0}, {1, 0.5f}, {0.5f, 1}, {0, 0.5f}};
  static constexpr Vec2 kTrianglePoints[6] = {{0, 0}, {1, 0}, {0, 1}, {0.5f, 0}, {0.5f, 0.5f}, {0, 0.5f}};
  const Vec2* points = p.isQuad ? kQuadPoints : kTrianglePoints;
  const int count = p.isQuad ? 8 : 6;
  const Vec3 centroid = world(p.isQuad ? Vec2{0.5f, 0.5f} : Vec2{1.0f / 3, 1.0f / 3});
  const Vec3 w1 = world({1, 0}) - world({0, 0}), w2 = world({0, 1}) - world({0, 0});
  const float lift = liftFor(length(w1) + length(w2), centroid);
  const Vec3 from = centroid + sideNormal * lift;
  for (int k = 0; k < count; ++k) {
    const Vec3 to = world(points[k]) + sideNormal * lift;
    ++*rays;
    if (segmentBlocked(scene, from, to)) return true;
  }
  return false;
}

bool elementCrossedByGeometry(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t element,
                              uint64_t* rays) {
  const SurfaceElement& e = hierarchy.elements()[element];
  return regionCrossedByGeometry(scene, hierarchy, e.patch, hierarchy.elementNormal(element), e.o, e.e1, e.e2, rays);
}

bool liftedSegmentBlocked(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t element, Vec3 a,
                          Vec3 b) {
  const SurfaceElement& e = hierarchy.elements()[element];
  const Patch& p = hierarchy.patches()[e.patch];
  const Vec2 d1 = e.e1, d2 = e.e2;
  const float size = length(p.edge1 * d1.x + p.edge2 * d1.y) + length(p.edge1 * d2.x + p.edge2 * d2.y);
  const Vec3 n = hierarchy.elementNormal(element);
  const float lift = liftFor(size, a);
  return segmentBlocked(scene, a + n * lift, b + n * lift);
}

bool patchesSeeEachOther(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t a, uint32_t b,
                         uint64_t* rays) {
  const Patch& pa = hierarchy.patches()[a];
  const Patch& pb = hierarchy.patches()[b];
  auto centroidOf = [](const Patch& p) {
    return p.origin + (p.edge1 + p.edge2) * (p.isQuad ? 0.5f : 1.0f / 3.0f);
  };
  const Vec3 ca = centroidOf(pa), cb = centroidOf(pb);
  const Vec3 d = cb - ca;
  const float distance = length(d);
  if (!(distance > 0)) return true;
  // In front of each other's plane; coplanar neighbours (a floor of many tiles) pass.
  const float tolerance = 1e-4f * distance;
  if (dot(pa.normal, d) < -tolerance || dot(pb.normal, d) > tolerance) return false;
  const Vec3 from = ca + pa.normal * liftFor(length(pa.edge1) + length(pa.edge2), ca);
  const Vec3 to = cb + pb.normal * liftFor(length(pb.edge1) + length(pb.edge2), cb);
  ++*rays;
  return !segmentBlocked(scene, from, to);
}

namespace {

// A cluster's tests (occluder_split.h): a leaf's member roots and member pairs; an interior
// cluster's children and its pairs across them (all, or a fixed hashed sample).
// `childReceives(c)` and `rootCrossed(patch)` answer for the parts below. childrenFirst: ask
// the children before tracing pairs (cheap when they are known, as bottom-up); otherwise
// after (asking them may mean testing their subtrees).
template <typename ChildReceives, typename RootCrossed>
bool clusterPassesTests(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t c, bool childrenFirst,
                        ChildReceives&& childReceives, RootCrossed&& rootCrossed, uint64_t* rays) {
  const auto& clusters = hierarchy.clusters();
  const auto& order = hierarchy.clusterPatchOrder();
  const Cluster& cluster = clusters[c];
  bool ok = true;
  if (cluster.firstChild == kNoIndex) {
    const uint32_t first = cluster.firstPatch, end = first + cluster.patchCount;
    for (uint32_t i = first; i < end && ok; ++i) ok = !rootCrossed(order[i]);
    for (uint32_t i = first; i < end && ok; ++i)
      for (uint32_t j = i + 1; j < end && ok; ++j) ok = patchesSeeEachOther(scene, hierarchy, order[i], order[j], rays);
    return ok;
  }
  auto childrenReceive = [&] { return childReceives(cluster.firstChild) && childReceives(cluster.firstChild + 1); };
  if (childrenFirst && !childrenReceive()) return false;
  const Cluster& a = clusters[cluster.firstChild];
  const Cluster& b = clusters[cluster.firstChild + 1];
  const uint64_t pairs = uint64_t(a.patchCount) * b.patchCount;
  if (pairs <= kClusterPairsTested) {
    for (uint32_t i = 0; i < a.patchCount && ok; ++i)
      for (uint32_t j = 0; j < b.patchCount && ok; ++j)
        ok = patchesSeeEachOther(scene, hierarchy, order[a.firstPatch + i], order[b.firstPatch + j], rays);
  } else {
    for (uint32_t t = 0; t < kClusterPairsTested && ok; ++t) {
      const uint64_t hash = mix64(mix64(uint64_t(c)) ^ t);
      const uint32_t i = uint32_t((hash & 0xffffffffu) % a.patchCount);
      const uint32_t j = uint32_t((hash >> 32) % b.patchCount);
      ok = patchesSeeEachOther(scene, hierarchy, order[a.firstPatch + i], order[b.firstPatch + j], rays);
    }
  }
  return ok && (childrenFirst || childrenReceive());
}

}  // namespace

std::vector<uint8_t> computeClusterReceivers(const RenderScene& scene, const ElementHierarchy& hierarchy,
                                             const std::vector<uint8_t>& patchRootCrossed, uint64_t* rays) {
  const auto& clusters = hierarchy.clusters();
  // Levels bottom-up (children follow their parents in the arena, so a cluster's depth is
  // its parent's plus one).
  std::vector<uint32_t> depth(clusters.size(), 0);
  uint32_t maxDepth = 0;
  for (size_t c = 1; c < clusters.size(); ++c) {
    depth[c] = depth[clusters[c].parent] + 1;
    maxDepth = std::max(maxDepth, depth[c]);
  }
  std::vector<std::vector<uint32_t>> levels(maxDepth + 1);
  for (uint32_t c = 0; c < clusters.size(); ++c) levels[depth[c]].push_back(c);
  std::vector<uint8_t> receives(clusters.size(), 0);
  std::vector<uint64_t> clusterRays(clusters.size(), 0);
  for (uint32_t d = maxDepth + 1; d-- > 0;) {
    const std::vector<uint32_t>& level = levels[d];
    // Each test is a pure function of the geometry and the finished level below: the same
    // flags for any thread count.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, level.size(), 16), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t k = range.begin(); k < range.end(); ++k) {
        const uint32_t c = level[k];
        receives[c] = clusterPassesTests(
                          scene, hierarchy, c, true, [&](uint32_t child) { return receives[child] != 0; },
                          [&](uint32_t patch) { return patchRootCrossed[patch] != 0; }, &clusterRays[c])
                          ? 1
                          : 0;
      }
    });
  }
  for (uint64_t r : clusterRays) *rays += r;
  return receives;
}

LazyClusterReceivers::LazyClusterReceivers(const RenderScene& scene, const ElementHierarchy& hierarchy)
    : scene_(scene), hierarchy_(hierarchy), state_(new std::atomic<uint8_t>[hierarchy.clusters().size()]) {
  for (size_t c = 0; c < hierarchy.clusters().size(); ++c) state_[c].store(kUntested, std::memory_order_relaxed);
}

bool LazyClusterReceivers::mayReceive(uint32_t cluster) const {
  const uint8_t known = state_[cluster].load(std::memory_order_acquire);
  if (known != kUntested) return known == kReceives;
  uint64_t rays = 0;
  const bool ok = clusterPassesTests(
      scene_, hierarchy_, cluster, false, [this](uint32_t child) { return mayReceive(child); },
      [&](uint32_t patch) { return elementCrossedByGeometry(scene_, hierarchy_, patch, &rays); }, &rays);
  // Racing threads compute the same answer; only the one that records it counts its rays.
  uint8_t expected = kUntested;
  if (state_[cluster].compare_exchange_strong(expected, ok ? kReceives : kRefused, std::memory_order_acq_rel))
    rays_.fetch_add(rays, std::memory_order_relaxed);
  return ok;
}

std::vector<uint8_t> LazyClusterReceivers::decided() const {
  std::vector<uint8_t> flags(hierarchy_.clusters().size());
  for (size_t c = 0; c < flags.size(); ++c) flags[c] = state_[c].load(std::memory_order_acquire) == kReceives ? 1 : 0;
  return flags;
}

void computeLeakGuards(ElementHierarchy& hierarchy, const RenderScene& scene) {
  // Front roots of diffuse patches, in parallel (each a pure function of the geometry).
  const std::vector<Patch>& patches = hierarchy.patches();
  std::vector<SurfaceElement>& elements = hierarchy.mutableElements();
  std::vector<uint8_t> crossed(patches.size(), 0);
  std::vector<uint64_t> rays(patches.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, patches.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t p = range.begin(); p < range.end(); ++p) {
      if (!patches[p].diffuse) continue;
      crossed[p] = elementCrossedByGeometry(scene, hierarchy, uint32_t(p), &rays[p]) ? 1 : 0;
      elements[p].occluderState = crossed[p] ? kOccluderCrossed : kOccluderClear;
    }
  });
  uint64_t guardRays = 0;
  for (uint64_t r : rays) guardRays += r;
  std::vector<uint8_t> receives;
  if (!hierarchy.clusters().empty()) receives = computeClusterReceivers(scene, hierarchy, crossed, &guardRays);
  hierarchy.setLeakGuards(std::move(receives), guardRays);
}

}  // namespace twopass
