// The participating media of a built scene as a path through it meets them
// (scene/gltf/README.md, "Participating media"): which media a point is in, the media a ray
// crosses at boundaries, index-matched boundaries that light passes through unbent, and the
// transmittance of a shadow ray. Read-only after construction and shared by every thread.
//
// The medium filling the scene (SceneDescription::sceneMedium) fills the bounding box of the
// scene's geometry: a ray leaving that box leaves the medium, so sunlight from a directional
// light reaches a hazy room, and a camera outside the box sees the haze only inside it.
#pragma once

#include <vector>

#include "media/homogeneous_medium.h"
#include "media/medium_stack.h"
#include "scene/render_scene.h"

namespace twopass {

// The part [begin, end) of a ray (in units of |direction|) that lies in one medium.
struct MediumSegment {
  float begin = 0, end = 0;
  bool empty() const { return !(end > begin); }
};

class SceneMedia {
 public:
  // `scene` must outlive this.
  explicit SceneMedia(const RenderScene& scene);

  // False for a scene without any medium: then no method need ask anything of this.
  bool any() const { return !models_.empty(); }
  const HomogeneousMedium& medium(MediumIndex index) const { return scene_.description().media[index]; }
  const HomogeneousMediumModel& model(MediumIndex index) const { return models_[index]; }
  // Absorbs but never scatters (every sigma_s channel 0): its transmittance is the whole
  // answer, with no free flight to sample.
  bool absorbsOnly(MediumIndex index) const { return absorbsOnly_[index]; }
  // Some material has an interior medium (a closed mesh bounds it): points must be looked up.
  bool hasVolumeMedia() const { return anyVolume_; }

  // The media `point` is in, found by walking a ray from it through every surface: a
  // boundary left before it was entered along the walk encloses the point. For the camera.
  MediumStack stackAt(Vec3 point) const;

  // Updates `stack` for a path leaving `point` (on a surface) in `direction`: crossing the
  // boundary of a volume of the surface's material enters or leaves its medium; surfaces of
  // materials without one change nothing. Call at index-matched boundaries and refractions.
  void cross(MediumStack& stack, const SurfacePoint& point, Vec3 direction) const;

  // Where the ray, hitting its next surface at tSurface (kInfinity for none), is in
  // `medium`: all of it for a volume medium, the part inside the scene's bounds for the
  // filling medium, nothing in vacuum.
  MediumSegment segment(MediumIndex medium, const Ray& ray, float tSurface) const;

  // Transmittance along a shadow ray (t in [0, ray.tMax), in units of |direction|) that
  // starts in `stack`: index-matched boundaries let it through (tinted, crossing their
  // media), any other surface blocks it (returns 0). `rays` counts the rays traced.
  Rgb transmittance(Ray ray, MediumStack stack, uint32_t& rays) const;

  // Most index-matched boundaries a path or shadow ray crosses in a row; more (a ray caught
  // between coincident faces) ends it.
  static constexpr int kMaxCrossings = 64;

 private:
  const RenderScene& scene_;
  std::vector<HomogeneousMediumModel> models_;
  std::vector<bool> absorbsOnly_;
  bool anyVolume_ = false;  // some material has an interior medium
};

}  // namespace twopass
