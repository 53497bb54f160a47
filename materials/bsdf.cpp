#include "materials/bsdf.h"

#include <cmath>

#include "core/sampling.h"

namespace twopass {

float fresnelDielectric(float cosThetaI, float etaI, float etaT) {
  cosThetaI = std::clamp(cosThetaI, 0.0f, 1.0f);
  const float sinThetaI2 = std::max(0.0f, 1.0f - cosThetaI * cosThetaI);
  const float ratio = etaI / etaT;
  const float sinThetaT2 = ratio * ratio * sinThetaI2;
  if (sinThetaT2 >= 1.0f) return 1.0f;
  const float cosThetaT = std::sqrt(1.0f - sinThetaT2);
  const float rs = (etaI * cosThetaI - etaT * cosThetaT) / (etaI * cosThetaI + etaT * cosThetaT);
  const float rp = (etaT * cosThetaI - etaI * cosThetaT) / (etaT * cosThetaI + etaI * cosThetaT);
  return 0.5f * (rs * rs + rp * rp);
}

Bsdf::Bsdf(MaterialKind kind, Rgb baseColor, float ior, Vec3 shadingNormal, Vec3 geometricNormal)
    : kind_(kind), baseColor_(baseColor), ior_(ior > 0.0f ? ior : 1.0f), shadingNormal_(shadingNormal),
      geometricNormal_(geometricNormal) {}

namespace {

// +1 or -1: which side of the geometric surface a direction is on (0 exactly in the plane).
float sideOf(Vec3 direction, Vec3 geometricNormal) {
  const float c = dot(direction, geometricNormal);
  return c > 0.0f ? 1.0f : (c < 0.0f ? -1.0f : 0.0f);
}

}  // namespace

Rgb Bsdf::evaluate(Vec3 wo, Vec3 wi) const {
  if (kind_ != MaterialKind::Diffuse) return Rgb(0.0f);
  const float side = sideOf(wo, geometricNormal_);
  // Reflection only: wi must leave on wo's side of the real surface (no light leaks).
  if (side == 0.0f || sideOf(wi, geometricNormal_) != side) return Rgb(0.0f);
  const float cosine = dot(wi, shadingNormal_) * side;
  return cosine > 0.0f ? baseColor_ * (kInvPi * cosine) : Rgb(0.0f);
}

float Bsdf::pdf(Vec3 wo, Vec3 wi) const {
  if (kind_ != MaterialKind::Diffuse) return 0.0f;
  const float side = sideOf(wo, geometricNormal_);
  if (side == 0.0f || sideOf(wi, geometricNormal_) != side) return 0.0f;
  return cosineHemispherePdf(dot(wi, shadingNormal_) * side);
}

std::optional<BsdfSample> Bsdf::sample(Vec3 wo, float uLobe, Vec2 u, TransportMode mode) const {
  std::optional<BsdfSample> s;
  switch (kind_) {
    case MaterialKind::Diffuse: s = sampleDiffuse(wo, u); break;
    case MaterialKind::Mirror: s = sampleMirror(wo); break;
    case MaterialKind::Dielectric: s = sampleDielectric(wo, uLobe, mode); break;
  }
  if (s && mode == TransportMode::Importance) {
    // Shading normals break reciprocity; particles need the adjoint (Veach 1997, 5.3):
    // |wo.ns| |wi.ng| / (|wo.ng| |wi.ns|), exactly 1 without vertex normals.
    const float denominator = std::fabs(dot(wo, geometricNormal_)) * std::fabs(dot(s->direction, shadingNormal_));
    if (!(denominator > 0.0f)) return std::nullopt;
    s->weight *= std::fabs(dot(wo, shadingNormal_)) * std::fabs(dot(s->direction, geometricNormal_)) / denominator;
  }
  return s;
}

std::optional<BsdfSample> Bsdf::sampleDiffuse(Vec3 wo, Vec2 u) const {
  const float side = sideOf(wo, geometricNormal_);
  if (side == 0.0f) return std::nullopt;
  const Vec3 n = shadingNormal_ * side;
  BsdfSample s;
  s.direction = normalize(Frame(n).toWorld(sampleCosineHemisphere(u)));
  const float cosine = dot(s.direction, n);
  // A shading normal tilted away from the geometric one can send wi under the surface.
  if (!(cosine > 0.0f) || sideOf(s.direction, geometricNormal_) != side) return std::nullopt;
  s.pdf = cosineHemispherePdf(cosine);
  s.weight = baseColor_;  // (rho / pi) cos / (cos / pi)
  return s;
}

std::optional<BsdfSample> Bsdf::sampleMirror(Vec3 wo) const {
  const float side = sideOf(wo, geometricNormal_);
  if (side == 0.0f) return std::nullopt;
  const Vec3 n = shadingNormal_ * side;
  BsdfSample s;
  s.direction = normalize(n * (2.0f * dot(wo, n)) - wo);
  if (sideOf(s.direction, geometricNormal_) != side) return std::nullopt;
  s.weight = baseColor_;
  s.pdf = 1.0f;
  s.specular = true;
  return s;
}

std::optional<BsdfSample> Bsdf::sampleDielectric(Vec3 wo, float uLobe, TransportMode mode) const {
  const float side = sideOf(wo, geometricNormal_);
  if (side == 0.0f) return std::nullopt;
  const bool entering = side > 0.0f;  // wo outside, on the front
  const float etaI = entering ? 1.0f : ior_;  // wo's side
  const float etaT = entering ? ior_ : 1.0f;
  Vec3 n = shadingNormal_ * side;
  float cosI = dot(wo, n);
  if (!(cosI > 0.0f)) {  // shading normal facing away from wo: fall back to the true one
    n = geometricNormal_ * side;
    cosI = dot(wo, n);
  }
  const float reflectance = fresnelDielectric(cosI, etaI, etaT);
  BsdfSample s;
  s.specular = true;
  if (uLobe < reflectance) {
    s.direction = normalize(n * (2.0f * cosI) - wo);
    if (sideOf(s.direction, geometricNormal_) != side) return std::nullopt;
    s.weight = Rgb(1.0f);  // F / P(reflect) = 1; dielectric reflection is untinted
    s.pdf = reflectance;
    return s;
  }
  const float eta = etaI / etaT;
  const float sinT2 = eta * eta * std::max(0.0f, 1.0f - cosI * cosI);
  const float cosT = std::sqrt(std::max(0.0f, 1.0f - sinT2));
  s.direction = normalize(wo * -eta + n * (eta * cosI - cosT));
  if (sideOf(s.direction, geometricNormal_) != -side) return std::nullopt;
  s.transmitted = true;
  s.pdf = 1.0f - reflectance;
  // Radiance is compressed into the denser medium: L_wo = (eta_wo / eta_wi)^2 L_wi.
  s.radianceScale = mode == TransportMode::Radiance ? eta * eta : 1.0f;
  s.weight = baseColor_ * s.radianceScale;  // (1 - F) / P(refract) = 1, tinted
  return s;
}

}  // namespace twopass
