#include "scene/scene_media.h"

#include <algorithm>
#include <cmath>

namespace twopass {
namespace {

// The walk that finds a point's media goes in a direction off every axis and diagonal, so it
// does not run along the walls, edges and diagonals of axis-aligned rooms and boxes.
const Vec3 kWalkDirection = normalize(Vec3(0.5281f, 0.7310f, 0.4323f));
constexpr int kMaxWalkHits = 4096;

}  // namespace

SceneMedia::SceneMedia(const RenderScene& scene) : scene_(scene) {
  const SceneDescription& description = scene.description();
  for (const HomogeneousMedium& medium : description.media) {
    models_.emplace_back(medium);
    absorbsOnly_.push_back(isBlack(medium.sigmaS));
  }
  for (const Material& material : description.materials) anyVolume_ |= material.interiorMedium != kVacuum;
}

MediumStack SceneMedia::stackAt(Vec3 point) const {
  MediumStack stack(scene_.description().sceneMedium);
  if (!anyVolume_) return stack;
  std::vector<MediumIndex> entered;    // along the walk, not yet left
  std::vector<MediumIndex> enclosing;  // left before entered: around the point, innermost first
  Ray ray{point, kWalkDirection};
  for (int i = 0; i < kMaxWalkHits; ++i) {
    const std::optional<Hit> hit = scene_.intersect(ray);
    if (!hit) break;
    const SurfacePoint surface = scene_.surfacePoint(ray, *hit);
    const MediumIndex medium = scene_.description().materials[surface.material].interiorMedium;
    if (medium != kVacuum) {
      if (dot(kWalkDirection, surface.geometricNormal) < 0.0f) {
        entered.push_back(medium);
      } else if (auto it = std::find(entered.rbegin(), entered.rend(), medium); it != entered.rend()) {
        entered.erase(std::next(it).base());
      } else {
        enclosing.push_back(medium);
      }
    }
    ray.origin = scene_.spawnRayOrigin(surface, kWalkDirection);
  }
  for (auto it = enclosing.rbegin(); it != enclosing.rend(); ++it) stack.enter(*it);
  return stack;
}

void SceneMedia::cross(MediumStack& stack, const SurfacePoint& point, Vec3 direction) const {
  const MediumIndex medium = scene_.description().materials[point.material].interiorMedium;
  if (medium == kVacuum) return;
  stack.cross(medium, dot(direction, point.geometricNormal) < 0.0f);
}

MediumSegment SceneMedia::segment(MediumIndex medium, const Ray& ray, float tSurface) const {
  if (medium == kVacuum) return {};
  if (medium != scene_.description().sceneMedium) {
    // Inside a closed volume every ray meets its boundary; one that does not has leaked.
    return tSurface < kInfinity ? MediumSegment{0.0f, tSurface} : MediumSegment{};
  }
  const Bounds3 bounds = scene_.bounds();
  float begin = 0.0f, end = tSurface;
  for (int axis = 0; axis < 3; ++axis) {
    const float origin = ray.origin[axis], direction = ray.direction[axis];
    const float lower = bounds.lower[axis], upper = bounds.upper[axis];
    if (direction == 0.0f) {
      if (origin < lower || origin > upper) return {};
      continue;
    }
    float near = (lower - origin) / direction, far = (upper - origin) / direction;
    if (near > far) std::swap(near, far);
    begin = std::max(begin, near);
    end = std::min(end, far);
  }
  return end > begin ? MediumSegment{begin, end} : MediumSegment{};
}

Rgb SceneMedia::transmittance(Ray ray, MediumStack stack, uint32_t& rays) const {
  Rgb result(1.0f);
  const Vec3 target = ray.origin + ray.direction * ray.tMax;  // kInfinity: a directional light
  const bool toInfinity = !(ray.tMax < kInfinity);
  for (int crossing = 0; crossing <= kMaxCrossings; ++crossing) {
    ++rays;
    const std::optional<Hit> hit = scene_.intersect(ray);
    const float tEnd = hit ? hit->t : ray.tMax;
    const MediumIndex medium = stack.current();
    if (medium != kVacuum) {
      const MediumSegment inside = segment(medium, ray, tEnd);
      if (!inside.empty()) result *= models_[medium].transmittance((inside.end - inside.begin) * length(ray.direction));
    }
    if (!hit) return result;
    if (!scene_.material(hit->triangle).isIndexMatchedBoundary()) return Rgb(0.0f);
    const SurfacePoint surface = scene_.surfacePoint(ray, *hit);
    result *= scene_.baseColor(surface);
    if (isBlack(result)) return result;
    cross(stack, surface, ray.direction);
    // On from the far side towards the same target (the same relative stop short of it).
    const Vec3 origin = scene_.spawnRayOrigin(surface, ray.direction);
    ray = toInfinity ? Ray{origin, ray.direction, kInfinity} : Ray{origin, target - origin, ray.tMax};
  }
  return Rgb(0.0f);
}

}  // namespace twopass
