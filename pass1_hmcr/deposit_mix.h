// How one iteration's deposits become irradiance in a patch tree (issue 22, "no bias at
// edges and corners" and "final's bias in real rooms").
//
// The refinement oracle pools each particle's power in the element at the level it chooses
// for that particle (the stop), and the level depends on where the particle came from. Two
// ways of turning pools into irradiance were measured and rejected:
// - Spreading each pool uniformly over its element (plain push-down) is biased wherever the
//   mix of levels varies inside an element: in a closed furnace the leaves along a cube's
//   edges came out 9-12% high and those a quarter of a face in 3-4% low.
// - Giving every hit the pool's mean density (each hit inside an element weighed by the
//   density of all hits in its stop) fixed the furnace, but still smoothed the irradiance at
//   the stop's size. Real rooms have the parts a camera sees lit and the parts it does not
//   (behind furniture, under worktops, the dark end of a board) in shadow: smoothing moved
//   light from the first into the second. The 1M-triangle country kitchen's back-room view
//   (lit only indirectly) read 3% dark in the first pass and 1.8% dark in `final`.
// So each hit counts in the leaf holding it, carrying the mean power of its stop's particles
// (which keeps the pool's averaging of particle powers): a leaf's irradiance is the sum of
// its hits' powers over its area, unbiased leaf by leaf, and the patch side keeps exactly
// the power deposited in its tree. The oracle decides where leaves are made and where links
// are recorded. Measured in bench/SPEED_ACCURACY.md, "Leaf densities".
// Tree by tree in parallel, each tree's hits in record order: the same bits for any thread
// count.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "pass1_hmcr/active_sets.h"  // Rgb64
#include "pass1_solution/element_hierarchy.h"

namespace twopass {

class DepositMix {
 public:
  // Per-element arrays as long as the arena (reserved to `capacity` when they must grow).
  void grow(size_t elementCount, size_t capacity);
  // One deposit into the patch tree: the root of its patch side, the element it was
  // deposited at and the hit's patch parameters.
  void add(uint32_t root, uint32_t stop, Vec2 uv) { pending_.push_back({root, stop, uv}); }
  // After the iteration's deposits (and the subdivisions they made): every hit's share of its
  // stop's power in the leaf holding it. `received`: power deposited per element.
  void resolve(const ElementHierarchy& h, const std::vector<Rgb64>& received);
  // After resolve: the irradiance of leaf e from the patch tree's deposits (0 without hits).
  Rgb leafIrradiance(const ElementHierarchy& h, uint32_t e) const {
    const double a = h.elements()[e].area;
    return a > 0 ? Rgb{float(power_[e].r / a), float(power_[e].g / a), float(power_[e].b / a)} : Rgb(0.0f);
  }
  // Forgets e's sum (push-pull, after reading it), ready for the next iteration.
  void clear(uint32_t e) { power_[e] = Rgb64{}; }

 private:
  struct Pending {
    uint32_t root, stop;
    Vec2 uv;
  };
  std::vector<Pending> pending_;
  std::vector<uint32_t> stopped_;  // hits of the iteration deposited at each element
  std::vector<Rgb64> power_;       // per leaf: the powers its hits carry
};

}  // namespace twopass
