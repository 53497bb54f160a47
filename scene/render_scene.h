// The render-ready scene: the editable SceneDescription plus an Embree BVH and per-triangle
// data both passes need (geometric normal, area). Built once, then read-only and
// shared by all threads.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "core/math.h"
#include "scene/scene_description.h"

namespace twopass {

struct Ray {
  Vec3 origin;
  Vec3 direction;  // need not be unit; t is measured in units of |direction|
  float tMax = kInfinity;
};

struct Hit {
  float t = kInfinity;
  uint32_t triangle = 0;
  float b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2 (Embree's u, v)
};

// What a shading routine needs at a ray hit.
struct SurfacePoint {
  Vec3 position;
  Vec3 geometricNormal;  // unit, on the front side of the triangle (CCW winding)
  Vec3 shadingNormal;    // unit, interpolated vertex normal (= geometricNormal without normals)
  Vec2 uv;
  uint32_t triangle = 0;
  uint32_t material = 0;
  bool frontFace = true;  // the ray arrived from the side geometricNormal points to
};

class RenderScene {
 public:
  // Builds the Embree scene (robust flag, high build quality). Throws SystemError when
  // Embree fails, InputError when the description has no triangles.
  explicit RenderScene(SceneDescription description);
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  const SceneDescription& description() const { return description_; }
  size_t triangleCount() const { return description_.geometry.triangleCount(); }

  std::optional<Hit> intersect(const Ray& ray) const;
  // True when anything blocks the ray before tMax.
  bool occluded(const Ray& ray) const;

  SurfacePoint surfacePoint(const Ray& ray, const Hit& hit) const;
  // Base colour times texture at the point (for Diffuse: the albedo).
  Rgb baseColor(const SurfacePoint& point) const;
  const Material& material(uint32_t triangle) const;

  Vec3 triangleNormal(uint32_t triangle) const;  // unit geometric normal (front side)
  float triangleArea(uint32_t triangle) const;
  // Uniform point on the triangle from two uniform numbers; also returns barycentrics.
  Vec3 sampleTrianglePoint(uint32_t triangle, Vec2 u, float* b1 = nullptr, float* b2 = nullptr) const;

  Bounds3 bounds() const { return bounds_; }

  // Where a ray leaving `point` (uses position, triangle, geometricNormal) in `direction`
  // should start: offsetRayOrigin along the geometric normal, after a small in-plane step
  // (16 ULPs of the largest coordinate) towards the triangle's centroid. That step matters
  // near edges far from the world origin: there the rounded hit point can land exactly on
  // the plane of the neighbouring triangle (a room's wall at a floor edge), and a ray from
  // it would hit that neighbour at t = 0. Use it for every continuation and shadow ray.
  Vec3 spawnRayOrigin(const SurfacePoint& point, Vec3 direction) const;

 private:
  SceneDescription description_;
  std::vector<Vec3> triangleNormals_;
  std::vector<float> triangleAreas_;
  Bounds3 bounds_;
  struct EmbreeState;
  std::unique_ptr<EmbreeState> embree_;
};

// Moves a ray origin off a surface, along the geometric normal towards the side
// `direction` leaves into, by an amount scaled to the position's floating-point magnitude
// (Wächter & Binder, Ray Tracing Gems ch. 6) instead of a global epsilon.
Vec3 offsetRayOrigin(Vec3 position, Vec3 geometricNormal, Vec3 direction);

}  // namespace twopass
