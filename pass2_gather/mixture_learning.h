// The BSDF share of the gather mixture per chain head, learned from a few gather samples
// at the head's own points before the render (Pass2Settings::adaptiveShare).
//
// Every leaf whose chain of receivers starts at one head gets the same link mixture
// (GatherMixture::chainHeads), so one share per head is as fine as the mixture itself. At
// points drawn by area over the head's leaves, directions are drawn from the mixture with
// the learning share kLearningShare (q); each is traced to its first hit and valued by pass
// 1's reflected radiance there (after mirrors and glass, the radiosity of the diffuse point
// they lead to), g = cos / pi x L. A link sample whose point is hidden has value 0, as in the
// render. For every candidate share a the same samples estimate the second moment of one
// gather sample, M(a) = mean(g^2 / (q p_a)), with p_a = a p_bsdf + (1 - a) p_link the exact
// mixture pdf: what the render pays, occlusion included, which the links alone cannot say
// (a fifth of the office's link samples aim at hidden points). The head takes the share
// minimizing (M(a) + (kPathNoise W(a) - kMeanWeight) mean^2) x cost(a), W(a) the mean squared
// weight of the step; a link sample and the link pdf at every hit cost more than a cosine
// sample, and share 1 skips both. Heads too small for a few samples learn together with
// their neighbours up the chain. Pass 1's value at a hit is averaged over enough particles
// that its noise does not look like light the links found (the link pdf follows that noise).
//
// Deterministic: the numbers come from (kSeed, head, sample), whatever the thread count.
// Only the sampling density depends on the result; the estimator stays unbiased.
#pragma once

#include <cstdint>

namespace twopass {

class GatherMixture;
class RenderScene;

struct MixtureLearning {
  // Points over all heads, shared by area, at most kMaxPoints per group; a head too small for
  // kMinPoints learns with the first receiver up its chain that large, and a group still too
  // small keeps share 1 (cosine sampling only), so the learning stays within the budget
  // (0.2 G instructions on the million-triangle kitchen, 2 G without that rule). Directions per point.
  static constexpr uint32_t kPointBudget = 1u << 15;
  static constexpr uint32_t kMinPoints = 8;
  static constexpr uint32_t kMaxPoints = 128;
  static constexpr uint32_t kDirectionsPerPoint = 2;
  // BSDF share of the learning samples: both techniques well represented.
  static constexpr float kLearningShare = 0.5f;
  // Lowest share a head may take (light pass 1 missed must still be found by cosine samples).
  static constexpr float kMinShare = 0.2f;
  // Weight of the squared mean taken off the second moment: 1 is the variance of one
  // gather sample (final reads pass 1 after it), 0 its second moment (guided's paths go on,
  // and their noise grows with the weight of the step).
  static constexpr float kMeanWeight = 0.5f;
  // The noise of the path beyond the hit, relative to the squared mean, which multiplies the
  // step's squared weight (f / p)^2: uneven weights cost even where the light is smooth.
  // 0 / 0.3 / 0.5 / 1 on the sun-patch room and the country kitchen: see bench/SPEED_ACCURACY.md.
  static constexpr float kPathNoise = 0.5f;
  // A share below 1 only if its modelled cost is at least this much lower than share 1's:
  // the estimate from a few dozen samples is noisy, and the lowest of 17 noisy values is low.
  static constexpr float kMargin = 0.1f;
  // Pass 1's values are read over the smallest region holding about this many particles
  // (spread evenly over the area): see smoothedReflected.
  static constexpr float kHitsPerValue = 16.0f;
  // Relative cost of a sample with share < 1 (the link pdf at every hit) and the extra cost
  // of a link sample over a cosine one.
  static constexpr float kLinkPdfCost = 0.05f;
  static constexpr float kLinkSampleCost = 0.1f;
  static constexpr uint64_t kSeed = 0x6c6561726e696e67ull;
  // Shares are stored in 8 bits: level / kShareLevels.
  static constexpr uint32_t kShareLevels = 255;
  static float shareOfLevel(uint32_t level) { return float(level) / float(kShareLevels); }
};

// Learns and stores every chain head's share in `mixture`; the scene must be the one pass 1
// solved. Parallel over heads (TBB).
void learnGatherShares(const RenderScene& scene, GatherMixture& mixture);

}  // namespace twopass
