// The mirror and glass vertices between a diffuse point and an emitter, classified the same
// way in both passes: whether next-event estimation can produce such a path (pass 2's glass
// light: refractions only, up to kMaxRefractions, that leave the glass parallel to where they
// entered it, as through a pane; its mirror light: one reflection in an exactly planar mirror
// patch), or only a gather ray that happens to find the emitter. Pass 1
// flags the emitted light of the second kind (kLinkCaustic), so that pass 2's final gather
// can take it from the links at its first gathering point instead of from rare gather rays
// (Pass2Settings::causticStandIn): the sparkles around glasses on a table.
// A light path and its reverse have the same class, so the two passes agree path by path.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "pass1_solution/element_hierarchy.h"

namespace twopass {

class RenderScene;

class SpecularChain {
 public:
  // The glass light's reach: refractions it follows before giving up.
  static constexpr int kMaxRefractions = 8;
  // Sine of the angle between the directions into and out of a chain of refractions above
  // which the glass light's estimate is no better than the gather's: its ray lands away from
  // the light point it aimed at (1 mm at 1 m), mostly on no emitter. Through curved glass (a
  // tumbler, a wine glass) chains deviate far more; through a pane, by float rounding.
  static constexpr float kMaxDeviation = 1e-3f;

  // One more specular vertex: a refraction through glass, or a reflection (onPlanarMirror:
  // in a mirror patch that isExactlyPlanarMirror); `in` and `out` are the unit directions
  // of travel before and after it (either way along the path: the class is the same).
  void add(bool refraction, bool onPlanarMirror, Vec3 in, Vec3 out) {
    if (vertices_ == 0) entry_ = in;
    exit_ = out;
    ++vertices_;
    onlyRefractions_ = onlyRefractions_ && refraction;
    planarMirror_ = vertices_ == 1 && !refraction && onPlanarMirror;
  }
  int vertices() const { return vertices_; }
  // Whether the chain leaves in the direction it came in (what the glass light needs).
  bool undeviated() const {
    return dot(entry_, exit_) > 0.0f && lengthSquared(cross(entry_, exit_)) <= kMaxDeviation * kMaxDeviation;
  }
  // Whether next-event estimation through glass or one planar mirror can produce this chain.
  bool reachableByLightSampling() const {
    return (vertices_ == 1 && planarMirror_) || (onlyRefractions_ && vertices_ <= kMaxRefractions && undeviated());
  }
  // Light along the chain that only gather rays find: at least one specular vertex, and not
  // reachable by light sampling.
  bool gatherOnly() const { return vertices_ > 0 && !reachableByLightSampling(); }

 private:
  int vertices_ = 0;
  Vec3 entry_{0.0f}, exit_{0.0f};
  bool onlyRefractions_ = true;
  bool planarMirror_ = false;
};

// A mirror patch whose vertices all lie in its plane and whose shading normals (if any) are
// its normal: reflection in it is exactly the mirror image, which pass 2's mirror light needs.
bool isExactlyPlanarMirror(const RenderScene& scene, const Patch& patch);

}  // namespace twopass
