// How one iteration's deposits become irradiance in a patch tree (issue 22, "no bias at
// edges and corners").
//
// The refinement oracle pools each particle's power in the element at the level it chooses
// for that particle, and the level depends on where the particle came from: light from a
// near source (the adjacent wall, at an edge or a corner) goes to small elements, light from
// far sources to large ones. Spreading each level's pool uniformly over its element, as
// plain push-down does, is then biased wherever the mix of levels varies inside an element:
// the far light a large element pooled is spread onto its edge strip as well, where the
// near light, landing on small elements there, already makes up the total. In a closed
// furnace (uniform irradiance) the leaves along a cube's edges came out 9-12% high and those
// a quarter of a face in 3-4% low, at every eps and with or without the penumbra descent,
// while depositing everything at one fixed level is exact.
//
// So each hit keeps its position: every hit contributes the *level density* of the element
// R that pooled it, D_R = P_R n_R / (A_R m_R) (P_R the power deposited at R, m_R the hits
// deposited there, n_R all hits of the iteration inside R), i.e. the mean power of R's
// particles times the density of all hits in R; an element's irradiance is the mean of D
// over the hits inside it (an element without hits takes its parent's), scaled so that the
// patch side keeps exactly the power deposited in its tree. The oracle's pooling then
// smooths only the total irradiance, never one level's share of it: in a furnace every D is
// the same and the result is exact, and an element whose hits all stopped at it gets P/A as
// before. Tree by tree in parallel, each tree's hits in record order: the same bits for any
// thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "pass1_hmcr/active_sets.h"
#include "pass1_solution/element_hierarchy.h"

namespace twopass {

class DepositMix {
 public:
  // Per-element arrays as long as the arena (reserved to `capacity` when they must grow).
  void grow(size_t elementCount, size_t capacity);
  // One deposit into the patch tree: the root of its patch side, the element it was
  // deposited at and the hit's patch parameters.
  void add(uint32_t root, uint32_t stop, Vec2 uv) { pending_.push_back({root, stop, uv}); }
  // After the iteration's deposits (and the subdivisions they made): hits inside every
  // element and the sums of their level densities. `received`: power deposited per element.
  void resolve(const ElementHierarchy& h, const std::vector<Rgb64>& received);
  // After resolve: the mean level density of the hits inside e (a leaf's irradiance), or
  // `fallback` when none.
  Rgb densityOr(uint32_t e, Rgb fallback) const { return inside_[e] > 0 ? mean(sum_[e], inside_[e]) : fallback; }
  // What a child of e without hits takes: the same mean over e's hits, but counting only
  // those deposited at e or above (pools that cover the child); `fallback` when e had none.
  // A child under a wall whose parent's hits all went to its lit siblings stays black.
  Rgb coveringOr(uint32_t e, Rgb fallback) const { return inside_[e] > 0 ? mean(cover_[e], inside_[e]) : fallback; }
  // The factor per channel that makes the leaves of the tree under `root` (irradiance: their
  // mean level density, the parent's where they had no hit) hold the power deposited in it.
  Rgb treeScale(const ElementHierarchy& h, uint32_t root, const std::vector<Rgb64>& received) const;
  // Forgets e's sums (push-pull, after reading them), ready for the next iteration.
  void clear(uint32_t e) {
    inside_[e] = 0;
    stopped_[e] = 0;
    sum_[e] = cover_[e] = Rgb64{};
  }

 private:
  struct Pending {
    uint32_t root, stop;
    Vec2 uv;
  };
  std::vector<Pending> pending_;
  std::vector<uint32_t> inside_;   // hits of the iteration inside each element
  std::vector<uint32_t> stopped_;  // hits of the iteration deposited at each element
  std::vector<Rgb64> sum_;         // sum over the hits inside of their level densities
  std::vector<Rgb64> cover_;       // the same over the hits deposited at the element or above
  static Rgb mean(const Rgb64& s, uint32_t n) { return {float(s.r / n), float(s.g / n), float(s.b / n)}; }
};

}  // namespace twopass
