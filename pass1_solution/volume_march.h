// Pass 1's light along a ray segment in a medium: what the volume elements scatter towards the
// ray's origin (their in-scattered radiance, isotropic, times the transmittance to them), and
// the transmittance of the whole segment, by which whatever lies behind is seen. Each leaf the
// segment crosses is integrated exactly (homogeneous media, a constant in-scattered radiance
// per leaf), so the march adds no noise. The first-pass image shows media with it; pass 2's
// final reads it along gather rays, as it reads a surface element's radiosity at their end.
#pragma once

#include "core/math.h"
#include "pass1_solution/pass1_solution.h"
#include "scene/scene_media.h"

namespace twopass {

struct MediumMarch {
  Rgb inScattered{0.0f};     // radiance towards the ray's origin, W/(m^2 sr)
  Rgb transmittance{1.0f};   // over the whole segment
};

// Fills solution.volumeOpenShare for the leaves that hold power: the share of K points
// uniform in the box from which a random ray reaches a surface's front or leaves the scene
// (two rays a point: a point is closed in only when both meet a back face, so one-sided
// sheets do not shut out the air around them). Particles scatter only in the open part, so
// their power spreads over it alone: without this, a box half filled by a cabinet shows half
// its light. Deterministic (points keyed by element), parallel.
void measureOpenVolume(const RenderScene& scene, Pass1Solution& solution);

// `ray` has a unit direction; `segment` is the part of it in `medium` (SceneMedia::segment).
MediumMarch marchThroughVolumeElements(const Pass1Solution& solution, const SceneMedia& media, MediumIndex medium,
                                       const Ray& ray, MediumSegment segment);

}  // namespace twopass
