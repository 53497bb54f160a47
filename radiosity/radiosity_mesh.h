// The uniform mesh classic radiosity solves on: every surface triangle of the scene cut into
// n x n similar elements, n = ceil(longest edge / element size). Vertices are shared between
// the elements of one triangle and welded, for Gouraud display, across triangles of the same
// material and plane whose subdivision points coincide (a quad's two triangles always do);
// elsewhere neighbouring triangles meet at T-junctions, where the display may show a seam.
//
// Radiosity treats every surface as ideally diffuse (the source lecture: "considerando a
// todas las superficies como idealmente difusas"), so mirrors and glass are elements too,
// diffuse with their base colour (mirror reflectance, glass tint) as albedo; they reflect
// nothing specularly and glass is opaque. Index-matched boundaries (glass of index 1, the
// invisible skins of media) get no elements: light and camera rays pass through them.
// Textured surfaces: each element takes the mean of 16 texture lookups over it.
// Both sides of every element hold light: each vertex has a front and a back irradiance.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "scene/render_scene.h"

namespace twopass {

struct RadiosityElement {
  uint32_t vertices[3];
  uint32_t triangle = 0;  // the scene triangle it is part of
  float area = 0;
  Vec3 normal;            // unit, the triangle's front
  Rgb albedo{0.0f};       // mean base colour over the element
  Rgb exitance[2] = {Rgb(0.0f), Rgb(0.0f)};  // emitted radiosity pi * Le, front and back, W/m^2
  Vec3 corner(const std::vector<Vec3>& positions, int k) const { return positions[vertices[k]]; }
};

// Where a point of a scene triangle lies in the mesh.
struct MeshLocation {
  uint32_t element = 0;
  float weights[3] = {1, 0, 0};  // of the element's vertices
};

class RadiosityMesh {
 public:
  // Throws InputError when elementSize is not positive and finite, or the mesh would exceed
  // maxElements.
  RadiosityMesh(const RenderScene& scene, float elementSize, uint64_t maxElements = uint64_t(1) << 27);

  const std::vector<RadiosityElement>& elements() const { return elements_; }
  const std::vector<Vec3>& positions() const { return positions_; }
  const std::vector<Vec3>& vertexNormals() const { return vertexNormals_; }  // the plane's front normal
  size_t vertexCount() const { return positions_.size(); }
  float elementSize() const { return elementSize_; }
  // Whether the triangle has elements (false for index-matched boundaries).
  bool meshed(uint32_t triangle) const { return subdivisions_[triangle] > 0; }
  // Only for meshed triangles; (b1, b2) Embree's barycentrics.
  MeshLocation locate(uint32_t triangle, float b1, float b2) const;
  size_t bytes() const;

 private:
  void addTriangle(const RenderScene& scene, uint32_t triangle, uint32_t n, struct VertexWelder& welder);

  float elementSize_;
  std::vector<RadiosityElement> elements_;
  std::vector<Vec3> positions_;
  std::vector<Vec3> vertexNormals_;
  std::vector<uint32_t> subdivisions_;   // per scene triangle, 0: not meshed
  std::vector<uint32_t> firstElement_;   // per scene triangle
};

// The default element size: the scene's bounding diagonal / kDiagonalsPerElement.
float defaultElementSize(const RenderScene& scene);

}  // namespace twopass
