// The phase share of the mixture at points in media, learned per chain head from a few
// samples at the head's own points before the render (measured by bench_volume_mixture, not used by the renderer: it gained nothing), as
// mixture_learning.h learns the surfaces' BSDF share.
//
// Every volume leaf whose chain starts at one head has the same link mixture
// (VolumeMixture::chainHeads). At points drawn by volume over the head's leaves, with a view
// direction wo uniform on the sphere (the phase function depends on it, the tables do not),
// directions come from the mixture with the learning share q; each is valued by pass 1's own
// radiance field, f = p(wo, wi) L1(wi) (firstPassRadianceInMedium), a hidden surface sample
// valued 0 as in the render. For every candidate share a the same samples estimate the
// variance of one sample, mean(f^2 / (q_pdf p_a)) - mean^2 with p_a the exact mixture pdf;
// the head takes the share minimizing variance x cost (a link sample and the link pdf cost
// more than phase sampling, share 1 skips both), share 1 unless another is kMargin better.
// Heads too small for kMinPoints of the budget learn with their neighbours up the chain; a
// group still too small keeps share 1.
//
// Deterministic: numbers from (kSeed, head, sample), whatever the thread count. Only the
// sampling density depends on the result.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "media/medium.h"

namespace twopass {

class GatherMixture;
class RenderScene;

struct VolumeLearning {
  static constexpr uint32_t kPointBudget = 1u << 13;
  static constexpr uint32_t kMinPoints = 8;
  static constexpr uint32_t kMaxPoints = 64;
  static constexpr uint32_t kDirectionsPerPoint = 4;
  static constexpr float kLearningShare = 0.5f;
  static constexpr float kMinShare = 0.2f;
  static constexpr float kMargin = 0.1f;
  static constexpr float kLinkPdfCost = 0.05f;
  static constexpr float kLinkSampleCost = 0.1f;
  static constexpr uint64_t kSeed = 0x766f6c6c6561726eull;
};

// Pass 1's radiance (luminance) arriving at x in `medium` from unit direction d: the volume
// leaves' in-scattered radiance times the transmittance, exact per leaf, up to the first
// surface hit, then (withSurfaces) that hit's reflected radiosity / pi times the
// transmittance (0 on mirror, glass or a medium's boundary). Emission and punctual lights
// are not in it (next-event estimation's).
float firstPassRadianceInMedium(const RenderScene& scene, const GatherMixture& mixture, MediumIndex medium, Vec3 x,
                                Vec3 d, bool withSurfaces = true);

// Learns and stores every volume chain head's phase share in `mixture` (parallel, TBB).
void learnMediumShares(const RenderScene& scene, GatherMixture& mixture);

}  // namespace twopass
