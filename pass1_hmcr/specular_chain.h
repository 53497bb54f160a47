// The mirror and glass vertices between a diffuse point and an emitter, classified the same
// way in both passes: whether next-event estimation can produce such a path (pass 2's glass
// light: refractions only, up to kMaxRefractions; its mirror light: one reflection in an
// exactly planar mirror patch), or only a gather ray that happens to find the emitter. Pass 1
// flags the emitted light of the second kind (kLinkCaustic), so that pass 2's final gather
// can take it from the links at its first gathering point instead of from rare gather rays
// (Pass2Settings::causticStandIn): the sparkles around glasses on a table.
// A light path and its reverse have the same class, so the two passes agree path by path.
#pragma once

#include <cstdint>

#include "pass1_hmcr/element_hierarchy.h"

namespace twopass {

class RenderScene;

class SpecularChain {
 public:
  // The glass light's reach: refractions it follows before giving up.
  static constexpr int kMaxRefractions = 8;

  // One more specular vertex: a refraction through glass, or a reflection (onPlanarMirror:
  // in a mirror patch that isExactlyPlanarMirror).
  void add(bool refraction, bool onPlanarMirror) {
    ++vertices_;
    onlyRefractions_ = onlyRefractions_ && refraction;
    planarMirror_ = vertices_ == 1 && !refraction && onPlanarMirror;
  }
  int vertices() const { return vertices_; }
  // Whether next-event estimation through glass or one planar mirror can produce this chain.
  bool reachableByLightSampling() const {
    return (vertices_ == 1 && planarMirror_) || (onlyRefractions_ && vertices_ <= kMaxRefractions);
  }
  // Light along the chain that only gather rays find: at least one specular vertex, and not
  // reachable by light sampling.
  bool gatherOnly() const { return vertices_ > 0 && !reachableByLightSampling(); }

 private:
  int vertices_ = 0;
  bool onlyRefractions_ = true;
  bool planarMirror_ = false;
};

// A mirror patch whose vertices all lie in its plane and whose shading normals (if any) are
// its normal: reflection in it is exactly the mirror image, which pass 2's mirror light needs.
bool isExactlyPlanarMirror(const RenderScene& scene, const Patch& patch);

}  // namespace twopass
