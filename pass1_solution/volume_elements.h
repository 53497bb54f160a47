// Volume elements of pass 1 (METHOD.md section 1, issue 24): per scattering medium a lazily
// refined octree of axis-aligned boxes (8 children of equal volume) over the medium's
// bounds: the box of its bounding meshes, or the scene's bounds for the medium filling the
// scene (scene/scene_media.h clips that medium to them). ElementKind::Volume ids index one
// arena shared by every medium; children are eight consecutive entries; nothing holds a
// pointer. Media that only absorb have no elements (nothing scatters in them).
//
// What a volume element holds (Pass1Solution::volumePower): the power scattered in it, W
// (RGB; interior elements the sum of their children). The in-scattered radiance a later
// first-pass image and pass 2 read is that power over 4 pi V: for an isotropic phase
// function, sigma_s / (4 pi) x fluence, W/(m^3 sr) (radiance gained per metre of a ray).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "media/medium.h"
#include "pass1_solution/element_hierarchy.h"

namespace twopass {

class RenderScene;

struct VolumeElement {
  Vec3 lower, upper;
  uint32_t medium = 0;  // index into SceneDescription::media
  uint32_t parent = kNoIndex;
  uint32_t firstChild = kNoIndex;  // eight consecutive children, child k in the octant of k's bits (x 1, y 2, z 4)
  uint8_t level = 0;
  bool isLeaf() const { return firstChild == kNoIndex; }
  float volume() const {
    const Vec3 d = upper - lower;
    return d.x * d.y * d.z;
  }
  Vec3 centre() const { return (lower + upper) * 0.5f; }
};

class VolumeElements {
 public:
  // Deepest octree level: a box 1/4096 of its root's edge.
  static constexpr int kMaxLevel = 12;

  // One root per medium that scatters (some sigma_s channel > 0) and has non-empty bounds.
  void build(const RenderScene& scene);

  const std::vector<VolumeElement>& elements() const { return elements_; }
  size_t size() const { return elements_.size(); }
  bool empty() const { return elements_.empty(); }
  // The root of a medium's octree, kNoIndex when it has none.
  uint32_t rootOf(MediumIndex medium) const {
    return medium < roots_.size() ? roots_[medium] : kNoIndex;
  }
  // Single-scattering albedo of a medium, per channel (sigma_s / sigma_t).
  Rgb albedoOf(MediumIndex medium) const { return medium < albedo_.size() ? albedo_[medium] : Rgb(0.0f); }
  // Scattering coefficient (luminance) of a medium, for the refinement oracle.
  float scatteringLuminance(MediumIndex medium) const {
    return medium < scattering_.size() ? scattering_[medium] : 0.0f;
  }
  // Henyey-Greenstein g of a medium.
  float asymmetryOf(MediumIndex medium) const { return medium < asymmetry_.size() ? asymmetry_[medium] : 0.0f; }

  // Creates the eight children of a leaf. Returns the first child's index.
  uint32_t subdivide(uint32_t element);
  // Which child of an interior element (or of a leaf, once split) holds `point`.
  static int childContaining(const VolumeElement& element, Vec3 point);
  // From `root` down to the leaf holding `point` (points outside go to the nearest octant).
  uint32_t leafContaining(uint32_t root, Vec3 point) const;
  // A point of the element at local coordinates u in [0, 1]^3.
  Vec3 pointIn(uint32_t element, Vec3 u) const;

  size_t bytesUsed() const;

  // For the solution file.
  std::vector<VolumeElement>& mutableElements() { return elements_; }
  std::vector<uint32_t>& mutableRoots() { return roots_; }
  const std::vector<uint32_t>& roots() const { return roots_; }
  // After loading: the per-medium tables from the scene (the elements come from the file).
  void rebuildMediumTables(const RenderScene& scene);

 private:
  std::vector<VolumeElement> elements_;
  std::vector<uint32_t> roots_;  // per medium
  std::vector<Rgb> albedo_;      // per medium
  std::vector<float> scattering_;
  std::vector<float> asymmetry_;
};

}  // namespace twopass
