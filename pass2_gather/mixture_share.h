// The BSDF share of the gather mixture at one receiver, chosen from its links' own statistics
// (Pass2Settings::adaptiveShare). Only the sampling density depends on it: the estimator
// divides by the exact mixture pdf with the same share, so any choice is unbiased.
//
// The model, per receiver R with link probabilities p_S (by irradiance, summing to 1):
//  - c_S, the probability that cosine sampling at R reaches the lit part of source S that R
//    sees: its projected solid angle over pi, which pass 1 gives as the irradiance E_S the
//    link delivered over the source's mean reflected radiosity (E = B Omega_proj / pi). Where
//    the p_S are close to the c_S the light is broad (cosine sampling already follows it);
//    where p_S >> c_S it is concentrated (a sun patch).
//  - v_S, the share of link samples towards S that see it: c_S over the same projected solid
//    angle from the geometry alone (the lit region's area and centre from R's centre,
//    bsdfHitProbability), at most 1. Small behind blinds and partitions, where links mislead.
//  - mu, the share of the light at a gathering point that the links do not describe (they
//    hold what the whole receiver saw, and few particles describe little): mu0 plus the rest
//    in proportion kUnknownHits / (hits + kUnknownHits), taken as spread like the cosine.
//  - With BSDF share a, the relative second moment of one gather sample is modelled as
//    (1 - mu)^2 sum_S p_S^2 / (a c_S + (1 - a) eta v_S p_S) + mu^2 / a, eta the share of link
//    samples that reach a point they aim at otherwise (below the surface at the gathering
//    point, say); a sample with a < 1 costs 1 + kLinkCost (the link pdf at every hit). The
//    share minimizing moment x cost on a grid from kMinShare to 1 is chosen.
// The constants were set by measurement on the sun-patch room, the office, the kitchen and
// the country kitchen (bench/SPEED_ACCURACY.md, "An adaptive gather mixture").
#pragma once

#include <cstdint>
#include <span>

#include "core/math.h"

namespace twopass {

struct LinkSpread {
  float linkProbability;  // p_S
  float bsdfProbability;  // c_S, of the part of the source visible from the receiver
  float visibleShare = 1;  // v_S: the share of link samples towards the source that see it
};

class MixtureShareModel {
 public:
  // Light at a point the links do not describe, even with many particles behind them.
  static constexpr float kUndescribedShare = 0.2f;
  // Hits at which half of the rest is taken as described (8 and 256 were worse).
  static constexpr float kUnknownHits = 64.0f;
  // Share of link samples that reach the point they aim at (79% measured on the kitchen).
  static constexpr float kLinkAcceptance = 0.8f;
  // Extra cost of a sample that evaluates the link pdf (guided on the kitchen: 15%).
  static constexpr float kLinkCost = 0.15f;
  // Smallest share chosen: light that pass 1 missed altogether must still be found. With 0.2
  // the office and the country kitchen were worse than the BSDF alone.
  static constexpr float kMinShare = 0.5f;
  // Shares are stored in 8 bits: level / kShareLevels.
  static constexpr uint32_t kShareLevels = 255;

  // The preferred share as a level in [kMinShare * kShareLevels, kShareLevels].
  static uint32_t preferredLevel(std::span<const LinkSpread> sources, uint32_t hits);
  static float shareOfLevel(uint32_t level) { return float(level) / float(kShareLevels); }
  // The modelled relative second moment times cost of share a (exposed for tests).
  static float modelledCost(std::span<const LinkSpread> sources, uint32_t hits, float a);

  // c_S: the probability that a cosine-distributed direction at `receiverCentre` (normal
  // `receiverNormal`, zero vector for a cluster: no orientation known) reaches a source of
  // `sourceArea` at `sourceCentre` facing `sourceNormal` (zero vector: a cluster). The
  // projected solid angle of a facing disk, A cos_S cos_R / (pi d^2 + A), which is at most 1;
  // an unknown orientation counts as a cosine of one half.
  static float bsdfHitProbability(Vec3 receiverCentre, Vec3 receiverNormal, Vec3 sourceCentre, Vec3 sourceNormal,
                                  float sourceArea);
};

}  // namespace twopass
