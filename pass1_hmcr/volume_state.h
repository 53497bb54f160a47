// The solver's side of the volume elements (issue 24): per element the power it received this
// iteration, its unshot power and its first deposit, and the three things an iteration does
// with them: apply deposits (refining the octree on demand), push-pull, and the shooting table.
// Everything runs serially in element order, so the result is the same for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "pass1_hmcr/active_sets.h"
#include "pass1_hmcr/particle_tracer.h"
#include "pass1_solution/pass1_solution.h"
#include "scene/scene_media.h"

namespace twopass {

class LightSampler;

class VolumeState {
 public:
  // `scene` must outlive this.
  explicit VolumeState(const RenderScene& scene);
  // Before the first iteration: builds solution.volumes when the scene has media (else
  // nothing: a scene without media pays for none of this).
  void setUp(Pass1Solution& solution, const LightSampler& lights);
  // The media, volume elements and their tables in an iteration's context (none without media).
  void describe(IterationContext& context, const Pass1Solution& solution, float minAreaFraction) const;
  bool any() const { return !unshot_.empty(); }

  // An iteration's deposits into volume elements (records with a volumeRoot), in record
  // order: first the octree is refined down to each deposit's depth (`maySplit(leaf)`: whether
  // a leaf may take its eight children under the memory budget), then each deposit goes to the
  // leaf holding its point, with its link (kLinkMedium) appended to `deposits`. Refining first
  // keeps a deposit in the place it landed: one made into a leaf that a later deposit of the
  // same iteration splits would be spread over the eight children by volume.
  void applyRecords(Pass1Solution& solution, const std::vector<ParticleRecord>& records,
                    std::vector<LinkDeposit>& deposits, const std::function<bool(uint32_t)>& maySplit);

  // After an iteration: received power pushed down to the leaves by volume, then held
  // (incremental: added to the scattered power and shot next; regular: the running average
  // keep x old + fresh x new, all of it shot next) and summed up. Returns the power the
  // elements scattered this iteration (sum of RGB, W).
  double pushPull(Pass1Solution& solution, bool regular, float keep, float fresh);

  // Appends the leaves with unshot power, in element order, weighted by it.
  void appendSources(const Pass1Solution& solution, std::vector<ShootingSource>& sources, double& total);
  // Entering the regular phase: from now on the elements shoot their whole scattered power.
  void beginRegular(const Pass1Solution& solution) { unshot_ = solution.volumePower; }

  const std::vector<Vec3>& anchors() const { return anchors_; }
  // The mean direction of the light each element received, into solution.volumeFlow.
  void storeFlow(Pass1Solution& solution) const;
  // The mean direction of travel of what element e received (zero before any deposit).
  Vec3 meanFlow(size_t e) const {
    return e < luminanceSum_.size() && luminanceSum_[e] > 0.0f ? directionSum_[e] / luminanceSum_[e] : Vec3(0.0f);
  }
  const std::vector<Rgb>& unshot() const { return unshot_; }

 private:
  void grow(Pass1Solution& solution);
  void pushPullElement(Pass1Solution& solution, uint32_t e, Rgb64 fromAbove, bool regular, float keep, float fresh,
                       double& scattered);

  const RenderScene& scene_;
  SceneMedia media_;
  std::vector<MediumStack> lightStacks_;  // per light of the sampler, the media at its position
  std::vector<MediumStack> patchStacks_;  // per patch, front then back: the media on that side
  std::vector<Rgb64> received_;
  std::vector<Rgb> unshot_;
  std::vector<Vec3> anchors_;  // first deposit, NaN until one
  // Per element: the sum of luminance x direction of travel of every deposit, and of the
  // luminance; flow_ the ratio (the mean direction, length <= 1) for the particle tracer.
  std::vector<Vec3> directionSum_;
  std::vector<float> luminanceSum_;
  std::vector<Vec3> flow_;
};

}  // namespace twopass
