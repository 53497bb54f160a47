// Scattering models: exact integrals, sampling against densities (chi-square), Fresnel.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"
#include "materials/bsdf.h"
#include "core/sampling.h"

namespace twopass {
namespace {

const Vec3 kUp{0, 0, 1};

Vec3 directionAt(float thetaDegrees, float phiDegrees = 0) {
  const float t = thetaDegrees * kPi / 180, p = phiDegrees * kPi / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

TEST(Lambert, ReflectsItsAlbedoExactlyIntegratedOverTheHemisphere) {
  // Midpoint quadrature of f cos over the hemisphere in (cos theta, phi): exact to 1e-4.
  const Rgb albedo{0.3f, 0.6f, 0.9f};
  const Bsdf bsdf(MaterialKind::Diffuse, albedo, 1.5f, kUp, kUp);
  const Vec3 wo = directionAt(40, 20);
  const int n = 400;
  Rgb sum(0.0f);
  double pdfSum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float c = (i + 0.5f) / n, phi = 2 * kPi * (j + 0.5f) / n;
      const float s = std::sqrt(1 - c * c);
      const Vec3 wi{s * std::cos(phi), s * std::sin(phi), c};
      const float dOmega = (1.0f / n) * (2 * kPi / n);
      sum += bsdf.evaluate(wo, wi) * dOmega;
      pdfSum += bsdf.pdf(wo, wi) * dOmega;
    }
  EXPECT_NEAR(sum.x, 0.3f, 1e-4f);
  EXPECT_NEAR(sum.y, 0.6f, 1e-4f);
  EXPECT_NEAR(sum.z, 0.9f, 1e-4f);
  EXPECT_NEAR(pdfSum, 1.0, 1e-4);
  // No transmission, and nothing for directions below the surface.
  EXPECT_TRUE(isBlack(bsdf.evaluate(wo, directionAt(120))));
  EXPECT_EQ(bsdf.pdf(wo, directionAt(120)), 0.0f);
}

TEST(Lambert, SampleWeightIsTheAlbedoAndPdfMatches) {
  const Bsdf bsdf(MaterialKind::Diffuse, Rgb(0.5f), 1.5f, kUp, kUp);
  const Vec3 wo = directionAt(10);
  for (int i = 0; i < 1000; ++i) {
    RandomStream rng(1, uint64_t(i), 0);
    const auto s = bsdf.sample(wo, rng.next1D(), rng.next2D(), TransportMode::Radiance);
    ASSERT_TRUE(s.has_value());
    ASSERT_FALSE(s->specular);
    ASSERT_NEAR(s->weight.x, 0.5f, 1e-6f);
    ASSERT_NEAR(s->pdf, bsdf.pdf(wo, s->direction), 1e-5f);
    const Rgb expectedWeight = bsdf.evaluate(wo, s->direction) / s->pdf;
    ASSERT_NEAR(expectedWeight.x, 0.5f, 1e-4f);
  }
}

TEST(Lambert, ReflectsOnTheSideThePathArrivesFrom) {
  const Bsdf bsdf(MaterialKind::Diffuse, Rgb(0.5f), 1.5f, kUp, kUp);
  const Vec3 below = directionAt(150);
  RandomStream rng(2, 0, 0);
  const auto s = bsdf.sample(below, 0.5f, rng.next2D(), TransportMode::Radiance);
  ASSERT_TRUE(s.has_value());
  EXPECT_LT(s->direction.z, 0.0f);
  EXPECT_GT(bsdf.evaluate(below, directionAt(170)).x, 0.0f);
}

// Chi-square test of cosine sampling: 10 x 8 bins in (cos^2 theta, phi) are equiprobable.
TEST(Lambert, CosineSamplingPassesAChiSquareTest) {
  const Bsdf bsdf(MaterialKind::Diffuse, Rgb(0.5f), 1.5f, kUp, kUp);
  const int thetaBins = 10, phiBins = 8, n = 160000;
  std::vector<double> counts(thetaBins * phiBins, 0.0);
  for (int i = 0; i < n; ++i) {
    RandomStream rng(3, uint64_t(i), 0);
    const auto s = bsdf.sample(kUp, rng.next1D(), rng.next2D(), TransportMode::Radiance);
    ASSERT_TRUE(s.has_value());
    // cos^2 theta is uniform under the cosine distribution; phi is uniform.
    const float c2 = s->direction.z * s->direction.z;
    float phi = std::atan2(s->direction.y, s->direction.x);
    if (phi < 0) phi += 2 * kPi;
    const int a = std::min(thetaBins - 1, int(c2 * thetaBins));
    const int b = std::min(phiBins - 1, int(phi / (2 * kPi) * phiBins));
    counts[size_t(a * phiBins + b)] += 1;
  }
  const double expected = double(n) / (thetaBins * phiBins);
  double chi2 = 0;
  for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
  // 79 degrees of freedom: the 99.9% quantile is about 124.
  EXPECT_LT(chi2, 124.0);
}

TEST(Mirror, ReflectsAboutTheShadingNormalWithItsReflectance) {
  const Rgb reflectance{0.9f, 0.5f, 0.2f};
  const Bsdf bsdf(MaterialKind::Mirror, reflectance, 1.5f, kUp, kUp);
  const Vec3 wo = directionAt(35, 60);
  const auto s = bsdf.sample(wo, 0.3f, {0.1f, 0.7f}, TransportMode::Radiance);
  ASSERT_TRUE(s.has_value());
  EXPECT_TRUE(s->specular);
  EXPECT_NEAR(s->direction.x, -wo.x, 1e-6f);
  EXPECT_NEAR(s->direction.y, -wo.y, 1e-6f);
  EXPECT_NEAR(s->direction.z, wo.z, 1e-6f);
  EXPECT_EQ(s->weight, reflectance);
  EXPECT_TRUE(isBlack(bsdf.evaluate(wo, s->direction)));  // a delta: nothing to evaluate
  EXPECT_EQ(bsdf.pdf(wo, s->direction), 0.0f);
}

TEST(Fresnel, KnownValues) {
  // Normal incidence: ((n - 1) / (n + 1))^2, from either side.
  EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(fresnelDielectric(1.0f, 1.5f, 1.0f), 0.04f, 1e-6f);
  // Brewster's angle atan(n): the p component vanishes, F = Rs / 2.
  const float brewster = std::atan(1.5f);
  const float ci = std::cos(brewster), ct = std::cos(kPi / 2 - brewster);
  const float rs = (ci - 1.5f * ct) / (ci + 1.5f * ct);
  EXPECT_NEAR(fresnelDielectric(ci, 1.0f, 1.5f), 0.5f * rs * rs, 1e-6f);
  // Grazing: everything is reflected; beyond the critical angle inside: total reflection.
  EXPECT_NEAR(fresnelDielectric(1e-6f, 1.0f, 1.5f), 1.0f, 1e-4f);
  const float critical = std::asin(1.0f / 1.5f);
  EXPECT_EQ(fresnelDielectric(std::cos(critical + 0.01f), 1.5f, 1.0f), 1.0f);
  EXPECT_LT(fresnelDielectric(std::cos(critical - 0.01f), 1.5f, 1.0f), 1.0f);
  // Reciprocity: the same F from both sides of a refracted pair (Snell).
  const float sinInside = std::sin(0.5f) / 1.5f;
  EXPECT_NEAR(fresnelDielectric(std::cos(0.5f), 1.0f, 1.5f),
              fresnelDielectric(std::sqrt(1 - sinInside * sinInside), 1.5f, 1.0f), 1e-6f);
}

TEST(Dielectric, ChoosesReflectionWithTheFresnelProbabilityAndObeysSnell) {
  const Bsdf bsdf(MaterialKind::Dielectric, Rgb(1.0f), 1.5f, kUp, kUp);
  const Vec3 wo = directionAt(60, 30);
  const float F = fresnelDielectric(wo.z, 1.0f, 1.5f);
  int reflected = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(4, uint64_t(i), 0);
    const auto s = bsdf.sample(wo, rng.next1D(), rng.next2D(), TransportMode::Importance);
    ASSERT_TRUE(s.has_value());
    ASSERT_TRUE(s->specular);
    // Importance transport conserves power: the weight is exactly 1 in both branches.
    ASSERT_NEAR(s->weight.x, 1.0f, 1e-6f);
    if (!s->transmitted) {
      ++reflected;
      ASSERT_NEAR(s->direction.z, wo.z, 1e-6f);
      ASSERT_NEAR(s->pdf, F, 1e-6f);
    } else {
      // Snell: sin_t = sin_i / n, in the plane of incidence, on the other side.
      const float sinT = std::sqrt(s->direction.x * s->direction.x + s->direction.y * s->direction.y);
      ASSERT_NEAR(sinT, std::sin(60 * kPi / 180) / 1.5f, 1e-5f);
      ASSERT_LT(s->direction.z, 0.0f);
      ASSERT_NEAR(s->direction.x * wo.y - s->direction.y * wo.x, 0.0f, 1e-5f);
      ASSERT_LT(s->direction.x * wo.x, 0.0f);  // continues forward
    }
  }
  EXPECT_NEAR(double(reflected) / n, F, 0.003);
}

TEST(Dielectric, RadianceScalesByEtaSquaredAndTintsTransmission) {
  const Rgb tint{0.9f, 0.8f, 0.7f};
  const Bsdf bsdf(MaterialKind::Dielectric, tint, 1.5f, kUp, kUp);
  // From outside (camera outside, light from inside): radiance divided by n^2 = 2.25.
  const auto in = bsdf.sample(directionAt(20), 0.99f, {0.5f, 0.5f}, TransportMode::Radiance);
  ASSERT_TRUE(in.has_value());
  ASSERT_TRUE(in->transmitted);
  EXPECT_NEAR(in->weight.x, 0.9f / 2.25f, 1e-6f);
  EXPECT_NEAR(in->radianceScale, 1.0f / 2.25f, 1e-6f);
  // From inside: multiplied by n^2.
  const auto out = bsdf.sample(directionAt(160), 0.99f, {0.5f, 0.5f}, TransportMode::Radiance);
  ASSERT_TRUE(out.has_value());
  ASSERT_TRUE(out->transmitted);
  EXPECT_NEAR(out->weight.y, 0.8f * 2.25f, 1e-5f);
  EXPECT_GT(out->direction.z, 0.0f);
  // Reflection is untinted.
  const auto reflected = bsdf.sample(directionAt(20), 0.0f, {0.5f, 0.5f}, TransportMode::Radiance);
  ASSERT_TRUE(reflected.has_value());
  EXPECT_FALSE(reflected->transmitted);
  EXPECT_EQ(reflected->weight, Rgb(1.0f));
}

TEST(Dielectric, TotalInternalReflectionAlwaysReflects) {
  const Bsdf bsdf(MaterialKind::Dielectric, Rgb(1.0f), 1.5f, kUp, kUp);
  const Vec3 inside = directionAt(180 - 50);  // 50 degrees from the inward normal > 41.8
  for (float u : {0.0f, 0.5f, 0.999f}) {
    const auto s = bsdf.sample(inside, u, {0.5f, 0.5f}, TransportMode::Radiance);
    ASSERT_TRUE(s.has_value());
    EXPECT_FALSE(s->transmitted);
    EXPECT_LT(s->direction.z, 0.0f);
    EXPECT_EQ(s->weight, Rgb(1.0f));
  }
}

// With a shading normal tilted from the geometric one, particle (importance) weights carry
// the adjoint factor |wo.ns| |wi.ng| / (|wo.ng| |wi.ns|) relative to camera (radiance) weights.
TEST(ShadingNormals, ImportanceWeightsCarryTheAdjointFactor) {
  const Vec3 ng = kUp, ns = normalize(Vec3(0.3f, 0.0f, 1.0f));
  const Vec3 wo = directionAt(50, 200);
  for (MaterialKind kind : {MaterialKind::Diffuse, MaterialKind::Mirror, MaterialKind::Dielectric}) {
    const Bsdf bsdf(kind, Rgb(0.7f), 1.5f, ns, ng);
    for (int i = 0; i < 200; ++i) {
      RandomStream rng(6, uint64_t(i), 0);
      const float uLobe = rng.next1D();
      const Vec2 u = rng.next2D();
      const auto radiance = bsdf.sample(wo, uLobe, u, TransportMode::Radiance);
      const auto importance = bsdf.sample(wo, uLobe, u, TransportMode::Importance);
      ASSERT_EQ(radiance.has_value(), importance.has_value());
      if (!radiance) continue;
      const Vec3 wi = radiance->direction;
      const float adjoint = std::fabs(dot(wo, ns)) * std::fabs(dot(wi, ng)) / (std::fabs(dot(wo, ng)) * std::fabs(dot(wi, ns)));
      const float expected = radiance->weight.x / radiance->radianceScale * adjoint;
      ASSERT_NEAR(importance->weight.x, expected, 1e-5f * expected) << "kind " << int(kind);
    }
  }
}

TEST(Sampling, UniformDiskAndSphereMoments) {
  double r2 = 0, z = 0, z2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(5, uint64_t(i), 0);
    const Vec2 d = sampleUniformDisk(rng.next2D());
    ASSERT_LE(d.x * d.x + d.y * d.y, 1.0f + 1e-6f);
    r2 += d.x * d.x + d.y * d.y;
    const Vec3 s = sampleUniformSphere(rng.next2D());
    ASSERT_NEAR(length(s), 1.0f, 1e-5f);
    z += s.z;
    z2 += s.z * s.z;
  }
  EXPECT_NEAR(r2 / n, 0.5, 0.003);  // E[r^2] = 1/2 on the unit disk
  EXPECT_NEAR(z / n, 0.0, 0.005);
  EXPECT_NEAR(z2 / n, 1.0 / 3.0, 0.003);
  EXPECT_NEAR(powerHeuristic(1.0f, 1.0f), 0.5f, 1e-6f);
  EXPECT_NEAR(powerHeuristic(3.0f, 1.0f), 0.9f, 1e-6f);
}

}  // namespace
}  // namespace twopass
