#include "pass1_solution/volume_march.h"

#include <algorithm>
#include <cmath>

namespace twopass {
namespace {

// Where a ray from `p` (inside the box) along `d` leaves the box.
float exitDistance(const VolumeElement& box, Vec3 p, Vec3 d) {
  float t = kInfinity;
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] > 0.0f) t = std::min(t, (box.upper[axis] - p[axis]) / d[axis]);
    else if (d[axis] < 0.0f) t = std::min(t, (box.lower[axis] - p[axis]) / d[axis]);
  }
  return std::max(t, 0.0f);
}

// Leaves a segment may cross before the march gives up (a degenerate box, a ray along a face).
constexpr int kMaxLeaves = 100000;

}  // namespace

MediumMarch marchThroughVolumeElements(const Pass1Solution& solution, const SceneMedia& media, MediumIndex medium,
                                       const Ray& ray, MediumSegment segment) {
  MediumMarch march;
  const Rgb sigmaT = media.medium(medium).sigmaT();
  const uint32_t root = solution.volumes.rootOf(medium);
  if (root == kNoIndex || solution.volumePower.size() != solution.volumes.size()) {
    march.transmittance = media.model(medium).transmittance(segment.end - segment.begin);
    return march;
  }
  const VolumeElements& volumes = solution.volumes;
  const float nudge = 1e-5f * length(volumes.elements()[root].upper - volumes.elements()[root].lower);
  float t = segment.begin;
  for (int step = 0; step < kMaxLeaves && t < segment.end; ++step) {
    const Vec3 p = ray.origin + ray.direction * t;
    const uint32_t leaf = volumes.leafContaining(root, p);
    const float t1 = std::min(segment.end, t + std::max(exitDistance(volumes.elements()[leaf], p, ray.direction), nudge));
    const float length = t1 - t;
    const Rgb source = solution.inScatteredRadiance(leaf);
    for (int c = 0; c < 3; ++c) {
      // The integral of T(s) j over the leaf's part of the segment, j constant there.
      const float attenuated = sigmaT[c] > 0.0f ? (1.0f - std::exp(-sigmaT[c] * length)) / sigmaT[c] : length;
      march.inScattered[c] += march.transmittance[c] * source[c] * attenuated;
      march.transmittance[c] *= std::exp(-sigmaT[c] * length);
    }
    t = t1;
  }
  return march;
}

}  // namespace twopass
