// The first-pass image through participating media (issue 24): along each segment of a camera
// path that lies in a medium, the light pass 1's volume elements scatter towards the camera
// (their in-scattered radiance, isotropic, times the transmittance to them), and the
// transmittance of the whole segment, by which whatever lies behind is seen. Each leaf the
// segment crosses is integrated exactly (homogeneous media, a constant in-scattered radiance
// per leaf), so the march adds no noise: the image shows pass 1's octree as flat shading
// shows its surface elements.
#pragma once

#include "core/math.h"
#include "pass1_solution/pass1_solution.h"
#include "scene/scene_media.h"

namespace twopass {

struct MediumMarch {
  Rgb inScattered{0.0f};     // radiance towards the ray's origin, W/(m^2 sr)
  Rgb transmittance{1.0f};   // over the whole segment
};

// `ray` has a unit direction; `segment` is the part of it in `medium` (SceneMedia::segment).
MediumMarch marchThroughVolumeElements(const Pass1Solution& solution, const SceneMedia& media, MediumIndex medium,
                                       const Ray& ray, MediumSegment segment);

}  // namespace twopass
