#include "pass1_hmcr/volume_state.h"

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "scene/light_sampler.h"
#include "scene/scene_media.h"

namespace twopass {

VolumeState::VolumeState(const RenderScene& scene) : scene_(scene), media_(scene) {}

void VolumeState::setUp(Pass1Solution& solution, const LightSampler& lights) {
  if (!media_.any()) return;
  solution.volumes.build(scene_);
  received_.clear();
  unshot_.clear();
  anchors_.clear();
  directionSum_.clear();
  luminanceSum_.clear();
  flow_.clear();
  solution.volumePower.clear();
  grow(solution);
  // Per light, the media at its position (a directional light's particles start outside the
  // scene: in the filling medium at most).
  lightStacks_.clear();
  const TriangleGeometry& geometry = scene_.description().geometry;
  for (uint32_t i = 0; i < lights.lightCount(); ++i) {
    const LightInfo& light = lights.lights()[i];
    if (light.kind != LightKind::Triangle) {
      lightStacks_.push_back(media_.stackAt(lights.sampleEmissionFrom(i, {0.5f, 0.5f}, {0.5f, 0.5f}).position));
      continue;
    }
    // An emitting triangle: the media on its front, where it emits (a lamp inside a fogged
    // room is in the fog; the filling medium at least).
    const uint32_t t = light.index;
    const Vec3 centre = (geometry.positions[geometry.indices[3 * t]] + geometry.positions[geometry.indices[3 * t + 1]] +
                         geometry.positions[geometry.indices[3 * t + 2]]) /
                        3.0f;
    lightStacks_.push_back(media_.stackAt(offsetRayOrigin(centre, scene_.triangleNormal(t), scene_.triangleNormal(t))));
  }
  // Per patch side, the media a particle reflected from it starts in: a room inside a closed
  // medium (dust in a box around the room) has every surface in it.
  patchStacks_.clear();
  if (media_.hasVolumeMedia()) {
    const std::vector<Patch>& patches = solution.hierarchy.patches();
    patchStacks_.resize(2 * patches.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, patches.size(), 256), [&](const auto& range) {
      for (size_t p = range.begin(); p != range.end(); ++p) {
        const Patch& patch = patches[p];
        const Vec3 centre = patch.origin + (patch.edge1 + patch.edge2) * (patch.isQuad ? 0.5f : 1.0f / 3.0f);
        patchStacks_[2 * p] = media_.stackAt(offsetRayOrigin(centre, patch.normal, patch.normal));
        patchStacks_[2 * p + 1] = media_.stackAt(offsetRayOrigin(centre, patch.normal, -patch.normal));
      }
    });
  }
}

void VolumeState::describe(IterationContext& context, const Pass1Solution& solution, float minAreaFraction) const {
  if (!media_.any()) return;
  context.media = &media_;
  context.volumes = &solution.volumes;
  context.lightStacks = &lightStacks_;
  context.patchStacks = patchStacks_.empty() ? nullptr : &patchStacks_;
  context.volumeAnchors = &anchors_;
  context.volumeUnshot = &unshot_;
  context.volumeFlow = &flow_;
  // The surfaces' minimum area fraction, as a fraction of a volume: the same edge ratio.
  context.minVolumeFraction = std::pow(minAreaFraction, 1.5f);
}

void VolumeState::grow(Pass1Solution& solution) {
  const size_t n = solution.volumes.size();
  received_.resize(n);
  anchors_.resize(n, Vec3(NAN));
  // A new child inherits its parent's direction of incoming light.
  while (directionSum_.size() < n) {
    const uint32_t parent = solution.volumes.elements()[directionSum_.size()].parent;
    directionSum_.push_back(parent == kNoIndex ? Vec3(0.0f) : directionSum_[parent] * 0.125f);
    luminanceSum_.push_back(parent == kNoIndex ? 0.0f : luminanceSum_[parent] * 0.125f);
  }
  // A new child starts with an eighth of its parent's values (push-pull replaces them).
  std::vector<Rgb>& power = solution.volumePower;
  while (unshot_.size() < n) {
    const uint32_t parent = solution.volumes.elements()[unshot_.size()].parent;
    unshot_.push_back(parent == kNoIndex ? Rgb(0.0f) : unshot_[parent] * 0.125f);
    power.push_back(parent == kNoIndex ? Rgb(0.0f) : power[parent] * 0.125f);
  }
}

void VolumeState::applyRecords(Pass1Solution& solution, const std::vector<ParticleRecord>& records,
                               std::vector<LinkDeposit>& deposits, const std::function<bool(uint32_t)>& maySplit) {
  VolumeElements& volumes = solution.volumes;
  for (const ParticleRecord& r : records) {
    if (r.volumeRoot == kNoIndex) continue;
    uint32_t e = r.volumeRoot;
    for (int level = 0; level < r.depth; ++level) {
      if (volumes.elements()[e].isLeaf()) {
        if (!maySplit(e)) break;
        volumes.subdivide(e);
        grow(solution);
      }
      e = volumes.elements()[e].firstChild + uint32_t(VolumeElements::childContaining(volumes.elements()[e], r.point));
    }
  }
  for (const ParticleRecord& r : records) {
    if (r.volumeRoot == kNoIndex) continue;
    const uint32_t e = volumes.leafContaining(r.volumeRoot, r.point);
    received_[e].add(r.power);
    if (std::isnan(anchors_[e].x)) anchors_[e] = r.point;
    const float weight = luminance(r.power);
    directionSum_[e] += r.direction * weight;
    luminanceSum_[e] += weight;
    deposits.push_back({ElementId::make(ElementKind::Volume, e), r.source, r.power, uint8_t(r.flags | kLinkMedium)});
  }
}

void VolumeState::pushPullElement(Pass1Solution& solution, uint32_t e, Rgb64 fromAbove, bool regular, float keep,
                                  float fresh, double& scattered) {
  const VolumeElement element = solution.volumes.elements()[e];
  Rgb64 here = received_[e];
  here.r += fromAbove.r, here.g += fromAbove.g, here.b += fromAbove.b;
  received_[e] = Rgb64{};
  Rgb& power = solution.volumePower[e];
  if (element.isLeaf()) {
    const Rgb fresh3 = here.over(1.0f);
    scattered += sumComponents(fresh3);
    if (regular) {
      power = power * keep + fresh3 * fresh;
      unshot_[e] = power;
    } else {
      power += fresh3;
      unshot_[e] = fresh3;
    }
    return;
  }
  // Power deposited above the leaves is spread over the children by volume (equal eighths).
  const Rgb64 share{here.r * 0.125, here.g * 0.125, here.b * 0.125};
  Rgb sum(0.0f), unshotSum(0.0f);
  for (uint32_t k = 0; k < 8; ++k) {
    const uint32_t c = element.firstChild + k;
    pushPullElement(solution, c, share, regular, keep, fresh, scattered);
    sum += solution.volumePower[c];
    unshotSum += unshot_[c];
  }
  power = sum;
  unshot_[e] = unshotSum;
}

double VolumeState::pushPull(Pass1Solution& solution, bool regular, float keep, float fresh) {
  double scattered = 0;
  for (uint32_t root : solution.volumes.roots())
    if (root != kNoIndex) pushPullElement(solution, root, Rgb64{}, regular, keep, fresh, scattered);
  return scattered;
}

void VolumeState::storeFlow(Pass1Solution& solution) const {
  solution.volumeFlow.resize(solution.volumes.size());
  for (size_t e = 0; e < solution.volumeFlow.size(); ++e) solution.volumeFlow[e] = meanFlow(e);
}

void VolumeState::appendSources(const Pass1Solution& solution, std::vector<ShootingSource>& sources,
                                double& total) {
  const auto& elements = solution.volumes.elements();
  flow_.resize(elements.size());
  for (uint32_t e = 0; e < elements.size(); ++e) flow_[e] = meanFlow(e);
  for (uint32_t e = 0; e < elements.size(); ++e) {
    if (!elements[e].isLeaf()) continue;
    const float weight = sumComponents(unshot_[e]);
    if (!(weight > 0)) continue;
    total += weight;
    sources.push_back({ElementId::make(ElementKind::Volume, e), unshot_[e], Rgb(0.0f), total});
  }
}

}  // namespace twopass
