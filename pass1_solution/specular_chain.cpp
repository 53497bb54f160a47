#include "pass1_solution/specular_chain.h"

#include <cmath>

#include "scene/render_scene.h"

namespace twopass {

bool isExactlyPlanarMirror(const RenderScene& scene, const Patch& patch) {
  if (scene.description().materials[patch.material].kind != MaterialKind::Mirror) return false;
  const TriangleGeometry& g = scene.description().geometry;
  const float tolerance = 1e-6f * std::sqrt(patch.area) + 1e-7f;
  for (const uint32_t t : patch.triangles) {
    if (t == kNoIndex) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = g.indices[3 * t + uint32_t(k)];
      if (!(std::fabs(dot(g.positions[v] - patch.origin, patch.normal)) <= tolerance)) return false;
      // A shading normal off the plane's would reflect elsewhere than the mirror image says.
      if (!g.normals.empty() && !(std::fabs(dot(g.normals[v], patch.normal)) > 1.0f - 1e-6f)) return false;
    }
  }
  return true;
}

}  // namespace twopass
