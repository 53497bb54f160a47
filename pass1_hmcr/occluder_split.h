// Light-leak guards of pass 1 (METHOD.md section 5, "a wall standing on a floor patch, two
// rooms sharing one floor polygon, clusters blind to visibility").
//
// A receiver spreads what it receives uniformly over its area, so an element that a wall
// crosses or stands on averages the light of both sides: light bleeds into the dark side and
// the lit side shows a dark band. The guard is geometric and computed once per element (not
// per particle): an element is "crossed" when a ray from its centroid to one of its corners
// or edge midpoints, lifted off the surface on the element's side, hits anything. Deposits
// that reach a crossed element continue into the child holding the hit, down to the minimum
// area (pass1_solver.cpp), like deposits below a gradient split. A crossed element that is
// already of the minimum area keeps its deposits, and shoots only from points that see the
// point of its first deposit (particle_tracer.cpp): otherwise particles would start under
// the wall, light the floor there, and from the element at the wall's far foot the room
// behind it.
//
// Clusters spread their irradiance over all member patches with no test of orientation or
// visibility. A cluster may receive only when its member patches can see each other (each
// in front of the other's plane, the segment between their centroids free) and none of them
// is crossed at its root; otherwise deposits go further down (particle_tracer.cpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/math.h"

namespace twopass {

class RenderScene;
class ElementHierarchy;

// SurfaceElement::occluderState values.
inline constexpr uint8_t kOccluderUntested = 0;
inline constexpr uint8_t kOccluderClear = 1;
inline constexpr uint8_t kOccluderCrossed = 2;

// Whether geometry crosses or stands on the region (o, e1, e2) of a patch side (normal
// `sideNormal`): rays from the centroid to the corners and edge midpoints, lifted off the
// surface by a small fraction of the region's size. Adds the rays traced to *rays.
bool regionCrossedByGeometry(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t patch,
                             Vec3 sideNormal, Vec2 o, Vec2 e1, Vec2 e2, uint64_t* rays);
// The same for an element of the arena.
bool elementCrossedByGeometry(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t element,
                              uint64_t* rays);

// Whether the segment between two points of an element, both lifted off its side as the
// crossing test lifts its rays, hits anything (the shooting test of a crossed element).
bool liftedSegmentBlocked(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t element, Vec3 a,
                          Vec3 b);

// Whether the front sides of two patches see each other: each centroid in front of (or in)
// the other's plane and the segment between the lifted centroids unblocked.
bool patchesSeeEachOther(const RenderScene& scene, const ElementHierarchy& hierarchy, uint32_t a, uint32_t b,
                         uint64_t* rays);

// Per cluster, 1 when it may receive deposits: both child clusters may receive, and its
// member patches see each other (a leaf cluster: every pair, and no member crossed at its
// front root (patchRootCrossed); an interior one: every pair across its two children when
// they number at most kClusterPairsTested, otherwise that many pairs chosen by a fixed hash,
// so a few hidden pairs of a large cluster can be missed). Levels bottom-up, each in
// parallel: the same result for any thread count.
inline constexpr uint32_t kClusterPairsTested = 32;
std::vector<uint8_t> computeClusterReceivers(const RenderScene& scene, const ElementHierarchy& hierarchy,
                                             const std::vector<uint8_t>& patchRootCrossed, uint64_t* rays);

// The light-leak guards of a freshly built hierarchy, all at once: the occluder state of
// every diffuse front root (elementCrossedByGeometry) and which clusters may receive.
void computeLeakGuards(ElementHierarchy& hierarchy, const RenderScene& scene);

// The same cluster flags decided on first use, for pass 1: it asks only about the clusters
// its deposits reach (and their subtrees), so a scene pays for the guards its particles use.
// On the 1M-triangle country kitchen the guards computed all at once were 38% of pass 1's
// instructions before its first particle. Each flag is a pure function of the geometry, so
// the flags do not depend on the thread count or on the order of the questions; racing
// threads may both test a cluster, and only the one that records the answer counts its rays.
class LazyClusterReceivers {
 public:
  LazyClusterReceivers(const RenderScene& scene, const ElementHierarchy& hierarchy);
  bool mayReceive(uint32_t cluster) const;  // thread-safe
  uint64_t rays() const { return rays_.load(std::memory_order_relaxed); }
  // 1 for every cluster decided to receive; 0 for the others and those never asked about.
  std::vector<uint8_t> decided() const;

 private:
  static constexpr uint8_t kUntested = 0, kReceives = 1, kRefused = 2;
  const RenderScene& scene_;
  const ElementHierarchy& hierarchy_;
  std::unique_ptr<std::atomic<uint8_t>[]> state_;  // per cluster
  mutable std::atomic<uint64_t> rays_{0};
};

}  // namespace twopass
