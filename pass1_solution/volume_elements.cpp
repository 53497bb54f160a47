#include "pass1_solution/volume_elements.h"

#include "scene/render_scene.h"

namespace twopass {
void VolumeElements::rebuildMediumTables(const RenderScene& scene) {
  const SceneDescription& d = scene.description();
  albedo_.clear();
  scattering_.clear();
  asymmetry_.clear();
  for (const HomogeneousMedium& medium : d.media) {
    albedo_.push_back(medium.albedo());
    scattering_.push_back(luminance(medium.sigmaS));
    asymmetry_.push_back(medium.g);
  }
}

void VolumeElements::build(const RenderScene& scene) {
  const SceneDescription& d = scene.description();
  elements_.clear();
  roots_.assign(d.media.size(), kNoIndex);
  rebuildMediumTables(scene);
  if (d.media.empty()) return;
  // Each medium's bounds: the box of the triangles whose material it fills.
  std::vector<Bounds3> bounds(d.media.size());
  const TriangleGeometry& g = d.geometry;
  for (size_t t = 0; t < g.materialIds.size(); ++t) {
    const MediumIndex medium = d.materials[g.materialIds[t]].interiorMedium;
    if (medium == kVacuum || medium >= bounds.size()) continue;
    for (int k = 0; k < 3; ++k) bounds[medium].extend(g.positions[g.indices[3 * t + k]]);
  }
  if (d.sceneMedium != kVacuum && d.sceneMedium < bounds.size()) bounds[d.sceneMedium].extend(scene.bounds());
  for (uint32_t m = 0; m < d.media.size(); ++m) {
    const Bounds3& b = bounds[m];
    if (isBlack(d.media[m].sigmaS) || b.empty()) continue;
    VolumeElement root;
    root.lower = b.lower;
    root.upper = b.upper;
    root.medium = m;
    if (!(root.volume() > 0)) continue;  // a flat medium cannot hold a collision
    roots_[m] = uint32_t(elements_.size());
    elements_.push_back(root);
  }
}

uint32_t VolumeElements::subdivide(uint32_t element) {
  const uint32_t first = uint32_t(elements_.size());
  const VolumeElement parent = elements_[element];
  const Vec3 mid = parent.centre();
  for (int k = 0; k < 8; ++k) {
    VolumeElement child;
    child.medium = parent.medium;
    child.parent = element;
    child.level = uint8_t(parent.level + 1);
    child.lower = {k & 1 ? mid.x : parent.lower.x, k & 2 ? mid.y : parent.lower.y, k & 4 ? mid.z : parent.lower.z};
    child.upper = {k & 1 ? parent.upper.x : mid.x, k & 2 ? parent.upper.y : mid.y, k & 4 ? parent.upper.z : mid.z};
    elements_.push_back(child);
  }
  elements_[element].firstChild = first;
  return first;
}

int VolumeElements::childContaining(const VolumeElement& element, Vec3 point) {
  const Vec3 mid = element.centre();
  return (point.x >= mid.x ? 1 : 0) | (point.y >= mid.y ? 2 : 0) | (point.z >= mid.z ? 4 : 0);
}

uint32_t VolumeElements::leafContaining(uint32_t root, Vec3 point) const {
  uint32_t e = root;
  while (!elements_[e].isLeaf()) e = elements_[e].firstChild + uint32_t(childContaining(elements_[e], point));
  return e;
}

Vec3 VolumeElements::pointIn(uint32_t element, Vec3 u) const {
  const VolumeElement& e = elements_[element];
  const Vec3 d = e.upper - e.lower;
  return {e.lower.x + d.x * u.x, e.lower.y + d.y * u.y, e.lower.z + d.z * u.z};
}

size_t VolumeElements::bytesUsed() const {
  return elements_.capacity() * sizeof(VolumeElement) + roots_.capacity() * 4 + albedo_.capacity() * sizeof(Rgb) +
         scattering_.capacity() * 4;
}

}  // namespace twopass
