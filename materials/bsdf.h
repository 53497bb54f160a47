// The three scattering models of METHOD.md section 0 at one surface point: Lambertian
// diffuse, ideal mirror, smooth dielectric. Directions are world-space unit vectors
// pointing AWAY from the surface: wo towards where the path came from, wi the other one.
#pragma once

#include <optional>

#include "core/math.h"
#include "materials/material.h"

namespace twopass {

// What travels along the path: radiance (camera paths: refraction scales by 1/eta^2) or
// importance/flux (particles from the lights: no eta^2 scaling, power is conserved; the
// weight carries the shading-normal adjoint factor so particles see the same surfaces).
enum class TransportMode : uint8_t { Radiance, Importance };

struct BsdfSample {
  Vec3 direction;     // wi, unit
  Rgb weight{0.0f};   // f * |cos(wi, n_s)| / pdf: multiply the path throughput by this
  float pdf = 0;      // solid-angle pdf; for specular lobes the lobe's choice probability
  bool specular = false;
  bool transmitted = false;  // crossed the surface (refraction)
  // Radiance mode only: the factor (eta_i / eta_t)^2 applied to the weight on refraction,
  // 1 otherwise. Russian roulette divides it out so it does not kill paths inside glass.
  float radianceScale = 1.0f;
};

// Exact Fresnel reflectance for unpolarized light at a smooth dielectric boundary.
// cosThetaI > 0: on the side of index etaI; the other side has index etaT. Returns 1 under
// total internal reflection.
float fresnelDielectric(float cosThetaI, float etaI, float etaT);

class Bsdf {
 public:
  // geometricNormal: the triangle's front-side unit normal; shadingNormal: the interpolated
  // one on the same side. The side wo lies on (by the geometric normal) is where the path
  // arrived: for a dielectric the front is outside (index 1), the back inside (index ior).
  // Diffuse and mirror surfaces reflect on whichever side the path arrives.
  Bsdf(MaterialKind kind, Rgb baseColor, float ior, Vec3 shadingNormal, Vec3 geometricNormal);

  bool isSpecular() const { return kind_ != MaterialKind::Diffuse; }
  MaterialKind kind() const { return kind_; }

  // f(wo, wi) * |cos(wi, n_s)|; zero for the specular models (they are Dirac deltas).
  Rgb evaluate(Vec3 wo, Vec3 wi) const;
  // Solid-angle density with which sample() returns wi; zero for the specular models.
  float pdf(Vec3 wo, Vec3 wi) const;
  // uLobe chooses reflection against refraction (dielectric); u the direction. Empty when
  // the sample is absorbed or invalid (e.g. it would pass through the geometric surface).
  std::optional<BsdfSample> sample(Vec3 wo, float uLobe, Vec2 u, TransportMode mode) const;

 private:
  std::optional<BsdfSample> sampleDiffuse(Vec3 wo, Vec2 u) const;
  std::optional<BsdfSample> sampleMirror(Vec3 wo) const;
  std::optional<BsdfSample> sampleDielectric(Vec3 wo, float uLobe, TransportMode mode) const;

  MaterialKind kind_;
  Rgb baseColor_;
  float ior_;
  Vec3 shadingNormal_;
  Vec3 geometricNormal_;
};

}  // namespace twopass
