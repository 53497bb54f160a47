// The homogeneous medium against its closed forms: Beer-Lambert transmittance, the free
// flight's estimators of transmittance and of single-scattering density in every channel of
// a coloured medium, and the Henyey-Greenstein phase function (normalized, mean cosine g,
// sampled with its own density).
#include "media/homogeneous_medium.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/rng.h"

namespace twopass {
namespace {

// Strongly coloured: blue scatters, red mostly absorbs, green is nearly clear.
const HomogeneousMedium kWine{"wine", Rgb(2.0f, 0.05f, 0.3f), Rgb(0.2f, 0.05f, 1.5f), 0.4f};

TEST(HomogeneousMedium, TransmittanceIsBeerLambertPerChannel) {
  const HomogeneousMediumModel medium(kWine);
  for (float d : {0.0f, 0.1f, 1.0f, 7.5f}) {
    const Rgb t = medium.transmittance(d);
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(t[c], std::exp(-kWine.sigmaT()[c] * d)) << "d " << d << " c " << c;
  }
}

// Over a segment of length L the free flight estimates, per channel, the transmittance
// T(L) = exp(-sigma_t L) (its no-event weight) and the scattering density's integral
// sigma_s / sigma_t (1 - T(L)) (its event weight): both exact in expectation, in every
// channel, whichever channel drew the distance (one chosen uniformly at random).
TEST(HomogeneousMedium, FreeFlightIsUnbiasedInEveryChannel) {
  const HomogeneousMediumModel medium(kWine);
  constexpr int kSamples = 400'000;
  for (float length : {0.3f, 2.0f}) {
    double passed[3] = {}, scattered[3] = {}, passedSq[3] = {}, scatteredSq[3] = {};
    for (int i = 0; i < kSamples; ++i) {
      RandomStream rng(17, uint64_t(i), 0);
      const float uDistance = rng.next1D();
      const FreeFlight f = medium.sampleFreeFlight(length, uDistance, std::min(2, int(rng.next1D() * 3.0f)));
      ASSERT_LE(f.distance, length);
      for (int c = 0; c < 3; ++c) {
        const double w = f.weight[c] / meanOf(f.pdfRatio);  // one-sample MIS over the channels
        (f.scattered ? scattered : passed)[c] += w;
        (f.scattered ? scatteredSq : passedSq)[c] += w * w;
      }
    }
    for (int c = 0; c < 3; ++c) {
      const double sigmaT = kWine.sigmaT()[c], transmitted = std::exp(-sigmaT * length);
      const double expectPassed = transmitted, expectScattered = kWine.sigmaS[c] / sigmaT * (1 - transmitted);
      auto standardError = [&](double sum, double sumSq) {
        const double mean = sum / kSamples;
        return std::sqrt(std::max(0.0, sumSq / kSamples - mean * mean) / kSamples);
      };
      EXPECT_NEAR(passed[c] / kSamples, expectPassed, 5 * standardError(passed[c], passedSq[c]) + 1e-6)
          << "L " << length << " channel " << c;
      EXPECT_NEAR(scattered[c] / kSamples, expectScattered, 5 * standardError(scattered[c], scatteredSq[c]) + 1e-6)
          << "L " << length << " channel " << c;
    }
  }
}

TEST(HomogeneousMedium, AnEmptyMediumNeverScatters) {
  const HomogeneousMediumModel empty(HomogeneousMedium{"air", Rgb(0.0f), Rgb(0.0f), 0.0f});
  for (float u : {0.0f, 0.5f, 0.999f}) {
    const FreeFlight f = empty.sampleFreeFlight(3.0f, u, 1);
    EXPECT_FALSE(f.scattered);
    EXPECT_EQ(f.distance, 3.0f);
    EXPECT_EQ(f.weight, Rgb(1.0f));
    EXPECT_EQ(f.pdfRatio, Rgb(1.0f));
  }
}

// Midpoint quadrature over the sphere of wi.
double integrateOverSphere(Vec3 wo, float g, int power) {
  constexpr int kTheta = 400, kPhi = 200;
  double sum = 0;
  const Frame frame(wo);
  for (int i = 0; i < kTheta; ++i)
    for (int j = 0; j < kPhi; ++j) {
      const double cosTheta = 1 - 2 * (i + 0.5) / kTheta, phi = 2 * M_PI * (j + 0.5) / kPhi;
      const double sinTheta = std::sqrt(1 - cosTheta * cosTheta);
      const Vec3 wi = frame.toWorld(Vec3(float(sinTheta * std::cos(phi)), float(sinTheta * std::sin(phi)), float(cosTheta)));
      const double value = henyeyGreenstein(wo, wi, g) * (power == 0 ? 1.0 : -double(dot(wo, wi)));
      sum += value * (2.0 / kTheta) * (2 * M_PI / kPhi);
    }
  return sum;
}

TEST(HenyeyGreenstein, IsNormalizedWithMeanCosineG) {
  const Vec3 wo = normalize(Vec3(0.3f, -0.5f, 0.8f));
  for (float g : {-0.7f, -0.2f, 0.0f, 0.3f, 0.8f}) {
    EXPECT_NEAR(integrateOverSphere(wo, g, 0), 1.0, 2e-3) << "g " << g;
    // Forward scattering: the mean cosine between the travel directions -wi and wo is g.
    EXPECT_NEAR(integrateOverSphere(wo, g, 1), g, 3e-3) << "g " << g;
  }
  EXPECT_FLOAT_EQ(henyeyGreenstein(wo, -wo, 0.0f), float(0.25 / M_PI));
}

TEST(HenyeyGreenstein, SamplesHaveTheFunctionAsDensityAndMeanCosineG) {
  const Vec3 wo = normalize(Vec3(-0.2f, 0.9f, 0.1f));
  for (float g : {-0.6f, 0.0f, 0.5f, 0.9f}) {
    constexpr int kSamples = 200'000;
    double cosine = 0, cosineSq = 0;
    for (int i = 0; i < kSamples; ++i) {
      RandomStream rng(3, uint64_t(i), 1);
      float pdf = 0;
      const Vec3 wi = sampleHenyeyGreenstein(wo, g, rng.next2D(), &pdf);
      ASSERT_NEAR(length(wi), 1.0f, 1e-4f);
      ASSERT_NEAR(pdf, henyeyGreenstein(wo, wi, g), 1e-4f * std::max(1.0f, pdf));
      const double c = -dot(wo, wi);
      cosine += c, cosineSq += c * c;
    }
    const double mean = cosine / kSamples;
    const double error = std::sqrt((cosineSq / kSamples - mean * mean) / kSamples);
    EXPECT_NEAR(mean, g, 5 * error + 1e-4) << "g " << g;
  }
}

}  // namespace
}  // namespace twopass
