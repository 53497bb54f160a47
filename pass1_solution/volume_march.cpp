#include "pass1_solution/volume_march.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/rng.h"
#include "core/sampling.h"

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

// Points per element for its open share, and the least share kept (a box whose points all
// look closed in still holds the power deposited in it).
constexpr int kOpenSamples = 32;
constexpr float kMinOpenShare = 1.0f / kOpenSamples;

bool reachesOpenSide(const RenderScene& scene, Vec3 point, Vec2 u) {
  const Vec3 direction = sampleUniformSphere(u);
  const std::optional<Hit> hit = scene.intersect(Ray{point, direction});
  return !hit || dot(direction, scene.triangleNormal(hit->triangle)) < 0.0f;
}

}  // namespace

void measureOpenVolume(const RenderScene& scene, Pass1Solution& solution) {
  const VolumeElements& volumes = solution.volumes;
  solution.volumeOpenShare.assign(volumes.size(), 1.0f);
  if (volumes.empty() || solution.volumePower.size() != volumes.size()) return;
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(volumes.size()), 64), [&](const auto& range) {
    for (uint32_t e = range.begin(); e != range.end(); ++e) {
      if (!volumes.elements()[e].isLeaf() || isBlack(solution.volumePower[e])) continue;
      RandomStream rng(0x6f70656e766f6cull, e, 0);  // "openvol"
      int open = 0;
      for (int k = 0; k < kOpenSamples; ++k) {
        // Stratified along x so that a wall through the box is found at a steady share.
        const Vec3 u{(float(k) + rng.next1D()) / kOpenSamples, rng.next1D(), rng.next1D()};
        const Vec3 point = volumes.pointIn(e, u);
        // Embree takes ray origins within about 1e18 only (a corrupt box is refused on load).
        if (!(std::fabs(point.x) < 1e17f && std::fabs(point.y) < 1e17f && std::fabs(point.z) < 1e17f)) continue;
        if (reachesOpenSide(scene, point, rng.next2D()) || reachesOpenSide(scene, point, rng.next2D())) ++open;
      }
      solution.volumeOpenShare[e] = std::max(float(open) / kOpenSamples, kMinOpenShare);
    }
  });
  // Interior elements: the volume-weighted mean of their children (parents precede children).
  for (uint32_t e = uint32_t(volumes.size()); e-- > 0;) {
    const VolumeElement& element = volumes.elements()[e];
    if (element.isLeaf()) continue;
    float sum = 0;
    for (uint32_t k = 0; k < 8; ++k) sum += solution.volumeOpenShare[element.firstChild + k];
    solution.volumeOpenShare[e] = sum / 8.0f;
  }
}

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
    const Rgb source = solution.inScatteredRadiance(leaf, -ray.direction);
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
