// The link mixture at points in media (issue 24, pass 2): the volume-element side of the
// gather mixture (gather_mixture.h; METHOD.md section 2 for surfaces). At a point x in a
// medium, inside volume leaf v, the links arriving at v and its octree ancestors give each
// source a probability in proportion to the in-scattered radiance it delivered (its power
// over the receiver's volume); a direction is drawn with probability `share` from the phase
// function, otherwise towards a point of a source chosen by those probabilities.
//
// As for surfaces: the receivers of the chain (v and its ancestors holding entries, found by
// skip pointers) are chosen by their total weight, then one entry by its own. Which links
// count: the surface rules (gather_mixture.h, GatherMixture::linkSourceShare: no punctual
// lights, a source's emitted share left out since next-event estimation counts direct
// light, mirror / glass links with all their power), plus volume sources, which emit
// nothing (share 1).
//
// Points on a source:
//  - surface elements and clusters as at surfaces (GatherMixture::samplePoint: down the
//    source tree by reflected power; uniform on a mirror / glass patch). The sample counts
//    only if the ray's first hit is that leaf at that distance (a hidden point has value 0),
//    so the pdf term is the surface one in the measure of first hits:
//    P p_S(z) d^2 / |cos_z| where the first hit z lies in S;
//  - volume elements: a uniform point in the box. Its direction's solid-angle density is the
//    chord integral (1 / V) * integral of t^2 dt over the whole part of the ray inside the box,
//    NOT clipped at the first surface hit, and every such sample counts (nothing is rejected):
//    the sample is only a direction, the path then flies along it through whatever is there.
//    Clipping would lower the density pointwise (the chord behind a wall left out) and reject
//    the samples behind it, so it can only raise the variance. A box partly outside its medium
//    (through a wall, a solid object, the dust box's margin) is sampled whole the same way:
//    the directions into its outside part carry the fog's share of nothing, unbiased, a waste
//    bounded by the volume fraction outside.
// The link pdf then integrates over the sphere to 1 minus the probability of a hidden
// surface sample. Sampling and pdf share the boxes and the surface regions only.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/math.h"
#include "media/medium.h"
#include "pass1_solution/pass1_solution.h"

namespace twopass {

class GatherMixture;

// The receivers of a chain, their weights in `probability`, made into probabilities and a cdf
// (the last exactly 1): the surface and volume mixtures' chains alike.
template <typename Receiver>
void normalizeChain(Receiver* receivers, int count, double totalWeight) {
  double running = 0;
  for (int i = 0; i < count; ++i) {
    Receiver& r = receivers[i];
    r.probability = float(r.probability / totalWeight);
    running += r.probability;
    r.cdf = float(running);
  }
  if (count > 0) receivers[count - 1].cdf = 1.0f;
}

// One usable link at a volume receiver.
struct VolumeMixtureEntry {
  ElementId source;       // surface element, cluster or volume element
  float probability = 0;  // P_{R,S}, over the entries of one receiver (sums to 1)
  float cdf = 0;          // cumulative, in the receiver's entry order (surface sources first)
  Rgb inScattered{0.0f};  // in-scattered radiance the link delivers, W/(m^3 sr) (power x share / (4 pi V))
};

// The mixture at one point in a medium: the receivers of its leaf's chain holding entries.
struct VolumeSources {
  static constexpr int kMaxReceivers = VolumeElements::kMaxLevel + 1;  // leaf to root
  struct Receiver {
    uint32_t first;         // entries in VolumeMixture
    uint32_t surfaceCount;  // surface and cluster sources, then volume sources
    uint32_t volumeCount;
    uint32_t surfaceFirst;  // what the pdf reads of them, compact
    uint32_t volumeFirst;
    float probability;      // P_R
    float cdf;
  };
  std::array<Receiver, kMaxReceivers> receivers;
  int count = 0;
  // The phase share learned for the chain's head (volume_learning.h; 1 until learned).
  float adaptiveShare = 1.0f;
  bool empty() const { return count == 0; }
};

// A link sample from a point x in a medium.
struct VolumeLinkSample {
  Vec3 direction;         // unit, from x
  Vec3 point;             // on or in the source
  float distance = 0;     // |point - x|
  // Surface sources: the leaf holding the point (the patch root for mirror / glass); the ray's
  // first hit must be that target at that distance (countsWith). Invalid for volume sources,
  // whose samples always count.
  ElementId surfaceTarget;
  // Whether the sample counts given the ray's first hit (GatherMixture::targetAt of it, its distance).
  bool countsWith(ElementId hitTarget, float hitDistance) const {
    if (!surfaceTarget.valid()) return true;
    return std::fabs(hitDistance - distance) <= 1e-3f * distance + 1e-6f && hitTarget == surfaceTarget;
  }
};

// A direction of the whole mixture (phase function or links) at a point in a medium.
struct MediumDirectionSample {
  Vec3 direction;
  bool fromLinks = false;
  VolumeLinkSample link;  // when fromLinks: the rule countsWith applies
};

class VolumeMixture {
 public:
  VolumeMixture() = default;  // no media: empty, no bytes
  // The tables of every volume element receiving usable links; `surfaces` gives the surface
  // sources' weights and regions. Deterministic.
  VolumeMixture(const Pass1Solution& solution, const GatherMixture& surfaces);

  // The volume leaf holding `point` in `medium`'s octree; invalid without one.
  ElementId leafAt(MediumIndex medium, Vec3 point) const;
  // The chain of `volumeLeaf` (any volume element): empty if none of it holds entries.
  void sourcesAt(ElementId volumeLeaf, VolumeSources& out) const;
  // One receiver's entries (empty for an element without).
  std::span<const VolumeMixtureEntry> entriesOf(ElementId volumeReceiver) const;
  std::span<const VolumeMixtureEntry> entriesOf(const VolumeSources::Receiver& r) const {
    return {entries_.data() + r.first, r.surfaceCount + r.volumeCount};
  }
  // The next receiver up a chain (invalid at its end).
  ElementId chainNext(ElementId volumeReceiver) const;

  // The entry uPick in [0, 1) chooses (receiver by P_R, then entry by P_{R,S}).
  const VolumeMixtureEntry& pick(const VolumeSources& sources, float uPick) const;
  // A link sample from `x`: the entry by uPick, its point by uChoice and uPoint (a volume
  // source takes (uChoice, uPoint) as the point's three coordinates in its box). False when
  // no point could be drawn (a source without reflected power, a point at x).
  bool sampleLink(const GatherMixture& surfaces, const VolumeSources& sources, Vec3 x, float uPick, float uChoice,
                  Vec2 uPoint, VolumeLinkSample* out) const;
  // The solid-angle link pdf of `direction` (unit) from x: surface terms where the first hit
  // (`hitTarget` from GatherMixture::targetAt, invalid for none, `hitDistance`, |cos| there)
  // lies in a source, plus every volume source's chord term.
  float linkPdf(const GatherMixture& surfaces, const VolumeSources& sources, Vec3 x, Vec3 direction,
                ElementId hitTarget, float hitDistance, float absCosHit) const;

  // The phase function's share actually used: 1 without links, else the share learned for
  // the chain's head (adaptive) or `share`.
  static float phaseShare(const VolumeSources& sources, float share, bool adaptive = false) {
    return sources.empty() ? 1.0f : adaptive ? sources.adaptiveShare : share;
  }
  // The receivers that start some leaf's chain, each with its leaves (volume element indices).
  struct ChainHeads {
    std::vector<ElementId> heads;
    std::vector<uint32_t> firstLeaf;  // heads.size() + 1 offsets into leaves
    std::vector<uint32_t> leaves;
  };
  ChainHeads chainHeads() const;
  // The phase share, as a level of MixtureLearning::kShareLevels, of the points whose chain
  // starts at `head` (volume_learning.h).
  void setShareLevel(ElementId head, uint32_t level);
  // The whole mixture: the phase function (wo towards the viewer, media/medium.h) with
  // probability phaseShare(sources, share), else sampleLink; `share` is the share chosen for
  // the point (or one learned by volume_learning.h). uTechnique picks the technique and, rescaled,
  // the entry. False for no sample (a zero-valued one).
  bool sampleDirection(const GatherMixture& surfaces, const VolumeSources& sources, const Medium& medium, Vec3 x,
                       Vec3 wo, float share, float uTechnique, float uChoice, Vec2 uDirection,
                       MediumDirectionSample* out) const;
  // Its pdf: phaseShare p_phase(wo, wi) + (1 - phaseShare) linkPdf.
  float directionPdf(const GatherMixture& surfaces, const VolumeSources& sources, const Medium& medium, Vec3 x,
                     Vec3 wo, Vec3 wi, float share, ElementId hitTarget, float hitDistance, float absCosHit) const;

  // The chord term of one box: (1 / V) * integral of t^2 dt over the part of the ray x + t d
  // (t >= 0, d unit) inside [lower, upper], the solid-angle density of a uniform point in it.
  static float chordDensity(Vec3 x, Vec3 direction, Vec3 lower, Vec3 upper, float inverseVolume);

  size_t receiverCount() const { return receiverCount_; }
  size_t entryCount() const { return entries_.size(); }
  size_t bytesUsed() const;

 private:
  struct ReceiverRecord {
    ElementId up;       // nearest strict ancestor holding entries
    float weight = 0;   // total link weight (in-scattered radiance, luminance); 0: no entries
    uint32_t first = 0;
    uint32_t surfaceCount = 0, volumeCount = 0;
    uint32_t surfaceFirst = 0, volumeFirst = 0;
    uint32_t shareLevel = 255;  // as a head: its learned phase share x 255 (1 until learned)
  };
  // What the pdf reads of a surface entry (as GatherMixture's EntryBounds) and of a volume one.
  struct SurfaceBounds {
    uint32_t begin, end;  // the source's leaf numbers
    float powerDensity;   // P_{R,S} / Phi_r(S)
    float areaDensity;    // P_{R,S} / A_S for mirror and glass sources, else 0
  };
  struct VolumeBounds {
    Vec3 lower, upper;
    float density;  // P_{R,S} / V
  };
  void buildEntries(const GatherMixture& surfaces);
  void linkReceivers();

  const Pass1Solution* solution_ = nullptr;
  std::vector<ReceiverRecord> records_;  // per volume element; empty without receivers
  std::vector<VolumeMixtureEntry> entries_;
  std::vector<SurfaceBounds> surfaceBounds_;  // per surface entry, in entry order
  std::vector<VolumeBounds> volumeBounds_;    // per volume entry, in entry order
  size_t receiverCount_ = 0;
};

}  // namespace twopass
