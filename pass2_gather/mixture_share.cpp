#include "pass2_gather/mixture_share.h"

#include <algorithm>
#include <cmath>

namespace twopass {

float MixtureShareModel::modelledCost(std::span<const LinkSpread> sources, uint32_t hits, float a) {
  const float undescribed = kUndescribedShare + (1.0f - kUndescribedShare) * kUnknownHits / (float(hits) + kUnknownHits);
  const float described = 1.0f - undescribed;
  double linked = 0;
  for (const LinkSpread& s : sources) {
    const double density =
        double(a) * s.bsdfProbability + double(1.0f - a) * kLinkAcceptance * s.visibleShare * s.linkProbability;
    if (density > 0) linked += double(s.linkProbability) * s.linkProbability / density;
  }
  const double moment = double(described) * described * linked + double(undescribed) * undescribed / a;
  const double cost = a < 1.0f ? 1.0 + kLinkCost : 1.0;
  return float(moment * cost);
}

uint32_t MixtureShareModel::preferredLevel(std::span<const LinkSpread> sources, uint32_t hits) {
  // A coarse grid is enough: the modelled cost is flat near its minimum.
  constexpr int kSteps = 16;
  const float lowest = kMinShare;
  float bestShare = 1.0f;
  float best = modelledCost(sources, hits, 1.0f);
  for (int i = 0; i < kSteps; ++i) {
    const float a = lowest + (1.0f - lowest) * float(i) / float(kSteps);
    const float cost = modelledCost(sources, hits, a);
    if (cost < best) best = cost, bestShare = a;
  }
  const uint32_t level = uint32_t(std::lround(bestShare * float(kShareLevels)));
  const uint32_t minLevel = uint32_t(std::ceil(kMinShare * float(kShareLevels)));
  return std::clamp(level, minLevel, kShareLevels);
}

float MixtureShareModel::bsdfHitProbability(Vec3 receiverCentre, Vec3 receiverNormal, Vec3 sourceCentre,
                                            Vec3 sourceNormal, float sourceArea) {
  if (!(sourceArea > 0)) return 0.0f;
  const Vec3 toSource = sourceCentre - receiverCentre;
  const float distanceSquared = dot(toSource, toSource);
  const float distance = std::sqrt(distanceSquared);
  const Vec3 direction = distance > 0 ? toSource / distance : Vec3(0.0f);
  const bool receiverKnown = dot(receiverNormal, receiverNormal) > 0;
  const bool sourceKnown = dot(sourceNormal, sourceNormal) > 0;
  // A centroid exactly sideways is still seen by part of the element: a floor on the cosine.
  constexpr float kMinCosine = 0.05f;
  const float cosReceiver = receiverKnown ? std::max(std::fabs(dot(receiverNormal, direction)), kMinCosine) : 0.5f;
  const float cosSource = sourceKnown ? std::max(std::fabs(dot(sourceNormal, direction)), kMinCosine) : 0.5f;
  const float projected = sourceArea * cosSource * cosReceiver;
  const float probability = projected / (kPi * distanceSquared + projected);
  return std::isfinite(probability) ? std::clamp(probability, 0.0f, 1.0f) : 1.0f;
}

}  // namespace twopass
