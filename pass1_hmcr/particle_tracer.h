// The per-thread part of a pass-1 iteration: one particle from its source (a leaf element
// with unshot radiosity, or a punctual light), through mirrors and glass, to the diffuse
// surface where it deposits. It only reads shared state and writes its own record, so
// particles can run on any thread in any order.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "media/medium_stack.h"
#include "pass1_solution/element_hierarchy.h"
#include "pass1_solution/pass1_settings.h"

namespace twopass {

class RenderScene;
class LightSampler;
class LazyClusterReceivers;
class SceneMedia;
class VolumeElements;

// One shooting unit of an iteration, in the order the systematic sampling walks them.
struct ShootingSource {
  ElementId id;          // a leaf surface or volume element, or a punctual light
  Rgb radiosity{0.0f};   // shot radiosity (surface), shot scattered power (volume) or the light's power (light)
  Rgb emittedShare{0.0f};  // per channel, the share of `radiosity` that is emission (surface)
  double cumulativeWeight = 0;  // sum of weights up to and including this source
};

struct ParticleRecord {
  Rgb power{0.0f};  // deposited at a diffuse surface (zero when none)
  Vec2 uv;          // patch parameters of the hit
  uint32_t patch = kNoIndex;  // kNoIndex: the particle deposited nothing
  uint32_t cluster = kNoIndex;  // the receiving cluster, or kNoIndex: the patch's tree
  uint8_t depth = 0;            // receiving element's depth in the patch tree (no cluster)
  ElementId source;
  uint8_t backSide = 0;
  uint8_t flags = 0;
  Rgb causticPower{0.0f};   // the part of `power` that kLinkCaustic links carry
  float escapedPower = 0;   // sum of RGB that left the scene
  float absorbedPower = 0;  // sum of RGB absorbed by mirrors and glass
  float absorbedInMedia = 0;  // sum of RGB absorbed in participating media (particle_media.h)
  // A deposit into a volume element: the root of the medium's octree (patch is then
  // kNoIndex), the collision point and, in `depth`, the octree depth the oracle chose.
  uint32_t volumeRoot = kNoIndex;
  Vec3 point;
  Vec3 direction;  // a volume deposit's direction of travel (for the element's re-emission)
  uint32_t rays = 0;        // rays traced: path segments plus penumbra shadow rays
};

struct IterationContext {
  const RenderScene* scene = nullptr;
  const LightSampler* lights = nullptr;
  const ElementHierarchy* hierarchy = nullptr;
  const Pass1Settings* settings = nullptr;
  const std::vector<ShootingSource>* sources = nullptr;
  uint32_t iteration = 0;
  uint64_t particleCount = 0;
  double totalWeight = 0;      // sum of the sources' weights (sum of RGB power)
  float systematicOffset = 0;  // in [0, 1), the same for every particle of the iteration
  float phiMax = 0;            // oracle scale: total emitted power (luminance)
  float minArea = 0;           // no element smaller than this
  // Shot radiosity of every element (area averages at interior ones) and cluster: the
  // source side of the oracle.
  const std::vector<Rgb>* elementRadiosity = nullptr;
  const std::vector<Rgb>* clusterRadiosity = nullptr;
  // Per element, patch parameters of the first deposit on an element crossed by geometry
  // (occluder_split.h), NaN elsewhere: such a leaf shoots only from points that see it.
  const std::vector<Vec2>* occluderAnchors = nullptr;
  // Per patch: isExactlyPlanarMirror (how SpecularChain classifies reflections).
  const std::vector<uint8_t>* planarMirrors = nullptr;
  // Which clusters may receive (occluder_split.h); null: every one.
  const LazyClusterReceivers* clusterReceivers = nullptr;
  // Participating media (null for a scene without any: then none of this is read). Per punctual
  // light the media at its position; per volume element its first deposit's point.
  const SceneMedia* media = nullptr;
  const VolumeElements* volumes = nullptr;
  const std::vector<MediumStack>* lightStacks = nullptr;
  // Per patch, front side then back: the media a particle leaving that side starts in (null:
  // the filling medium, where no medium has a boundary mesh).
  const std::vector<MediumStack>* patchStacks = nullptr;
  const std::vector<Vec3>* volumeAnchors = nullptr;
  const std::vector<Rgb>* volumeUnshot = nullptr;  // per volume element (interior: sums)
  // Per volume element, the mean direction of travel of the light it received (power-weighted,
  // length <= 1): its re-emission follows the phase function about it (VolumeState::flowOf).
  const std::vector<Vec3>* volumeFlow = nullptr;
  float minVolumeFraction = 0;  // no volume element smaller than this share of its root
};

ParticleRecord traceParticle(const IterationContext& context, uint64_t particle);

// The shooting table of an iteration: punctual lights by their power (when emissionShot: the
// first incremental iteration and every regular one), then, in element order, every marked
// leaf with unshot radiosity by area x |unshot|. Sets *totalWeight to the sum.
std::vector<ShootingSource> collectShootingSources(const LightSampler& lights, const ElementHierarchy& h,
                                                   const std::vector<uint8_t>& sourceMarks,
                                                   const std::vector<Rgb>& unshot, bool emissionShot,
                                                   double* totalWeight);

}  // namespace twopass
