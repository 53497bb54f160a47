// The pass-1 solver's state between iterations (class Solver), shared by pass1_solver.cpp
// (the iteration loop, deposits, refinement) and pass1_push_pull.cpp (push-pull and the
// splits at irradiance discontinuities). Internal to pass1_hmcr/.
#pragma once

#include <memory>
#include <vector>

#include "core/math.h"
#include "pass1_hmcr/active_sets.h"
#include "pass1_hmcr/deposit_mix.h"
#include "pass1_hmcr/incremental_plan.h"
#include "pass1_hmcr/memory_budget.h"
#include "pass1_hmcr/occluder_split.h"
#include "pass1_hmcr/particle_tracer.h"
#include "pass1_hmcr/pass1_progress.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_hmcr/volume_state.h"
#include "pass1_solution/specular_chain.h"
#include "pass1_solution/volume_march.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass::pass1detail {

enum class Phase { Incremental, Regular };

// Everything one solve keeps between iterations, besides the solution itself.
class Solver {
 public:
  Solver(const RenderScene& scene, const Pass1Settings& settings, Pass1Solution& solution)
      : scene_(scene), settings_(settings), sol_(solution), lights_(scene), volumes_(scene) {}

  void run(const ProgressCallback& progress, const CancelToken* cancel, const Pass1IterationCallback& onIteration);

 private:
  Rgb emissionOf(uint32_t element) const {
    const SurfaceElement& e = sol_.hierarchy.elements()[element];
    const Patch& p = sol_.hierarchy.patches()[e.patch];
    return e.backSide ? p.backExitance : p.frontExitance;
  }
  void growState();  // keeps the per-element arrays as long as the element arena
  uint32_t subdivide(uint32_t element);
  bool maySplit(uint32_t leaf);  // whether its four children fit the memory budget (notes refusals)
  bool descendsPastOccluder(uint32_t element);  // tests the element on first use
  void applyRecords(const std::vector<ParticleRecord>& records, std::vector<LinkDeposit>& deposits);
  void pushPull(Phase phase, double regularWeight, double newWeight);
  uint64_t pushPullElement(uint32_t e, Rgb fromCluster, Phase phase, float keep, float fresh, double totals[4],
                           uint8_t& activity);
  void rescanActivity();  // every patch's activity flags and source marks from scratch

  const RenderScene& scene_;
  const Pass1Settings& settings_;
  Pass1Solution& sol_;
  LightSampler lights_;
  VolumeState volumes_;  // media and volume elements (volume_state.h); empty without media
  std::vector<Rgb> unshot_;  // radiosity to shoot next (incremental: unshot; regular: total B)
  std::vector<Rgb64> received_;
  DepositMix mix_;  // where the iteration's deposits landed (deposit_mix.h)
  std::vector<uint32_t> hits_;        // deposits at each element, all iterations
  std::vector<Vec2> occluderAnchors_;  // see IterationContext::occluderAnchors
  std::vector<uint8_t> splitMarks_;   // leaves at an irradiance discontinuity, to split
  std::vector<uint8_t> refused_;      // leaves the memory budget kept from splitting
  double splitBudget_ = 0;            // eps Phi_max
  void splitAtDiscontinuities();
  // Sparse bookkeeping (active_sets.h): what push-pull visits, which elements may shoot.
  PatchActivity activity_;
  std::vector<uint32_t> visited_;     // patches the last push-pull visited, ascending
  bool clustersStale_ = true;         // cluster radiosity to recompute over all clusters
  std::vector<uint8_t> sourceMarks_;  // per element: may hold unshot radiosity
  std::vector<uint8_t> planarMirrors_;  // per patch: isExactlyPlanarMirror
  std::vector<Rgb> fromCluster_;      // per visited patch
  std::vector<double> totals_;        // per visited patch
  ClusterTables clusters_;
  void updateClusterRadiosity();
  float minArea_ = 0;
  MemoryBudget budget_{0};
  uint32_t linkCap_ = 0;  // per receiver: the settings' cap, lowered near the memory limit
  std::unique_ptr<LazyClusterReceivers> clusterReceivers_;
  // Per-iteration energy sums (sum of RGB, W).
  double escaped_ = 0, absorbedSpecular_ = 0, absorbedDiffuse_ = 0, reflected_ = 0;
  double absorbedMedia_ = 0, scatteredVolume_ = 0;  // in media; scattered by volume elements
  double deviation_ = 0, reference_ = 0;
};

}  // namespace twopass::pass1detail
