// The radiance estimate alone: a uniform photon field on a plane gives its irradiance with
// either filter (the cone filter's 1 - 2/3 normalisation, Epanechnikov's 1/2), photons from
// behind or on a surface facing away are left out, and unit vectors survive their 32 bits.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"
#include "photonmap/photon_map.h"

namespace twopass {
namespace {

// A regular grid of photons of power `power` at spacing h on the plane y = 0, arriving from
// above (direction -y, normal +y), covering [-half, half]^2.
std::vector<Photon> uniformField(float h, float half, Rgb power, Vec3 direction = {0, -1, 0}, Vec3 normal = {0, 1, 0}) {
  std::vector<Photon> photons;
  for (float x = -half; x <= half; x += h)
    for (float z = -half; z <= half; z += h)
      photons.push_back({{x + 0.25f * h, 0.0f, z + 0.5f * h}, power, encodeUnitVector(direction), encodeUnitVector(normal)});
  return photons;
}

TEST(PhotonEstimate, AUniformFieldGivesItsIrradianceWithEitherFilter) {
  const float h = 0.01f;  // 1 cm: each photon stands for 1e-4 m^2
  const Rgb power(2e-4f, 1e-4f, 5e-5f);
  const PhotonMap map(uniformField(h, 0.5f, power));
  const Rgb expected = power / (h * h);  // 2, 1, 0.5 W/m^2
  for (const PhotonFilter filter : {PhotonFilter::Cone, PhotonFilter::Epanechnikov}) {
    for (const int k : {50, 200, 800}) {
      const PhotonEstimate e = map.irradiance({0.003f, 0.0f, -0.002f}, {0, 1, 0}, k, 1.0f, filter);
      EXPECT_EQ(e.found, k);
      EXPECT_EQ(e.used, k);
      // A disk of k grid photons: its edge cuts the grid, an error of order 1 / sqrt(k) for
      // the flat kernel, far less for these two (their weight vanishes at the edge).
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(e.irradiance[c] / expected[c], 1.0, 0.03) << k << " " << c;
    }
  }
}

TEST(PhotonEstimate, FewerPhotonsThanKDivideByTheMaximumRadius) {
  const PhotonMap map(uniformField(0.01f, 0.5f, Rgb(1e-4f)));
  // 0.05 m: about 78 photons in the disk; k = 1000 is not reached, so the disk is the maximum one.
  const PhotonEstimate e = map.irradiance({0, 0, 0}, {0, 1, 0}, 1000, 0.05f, PhotonFilter::Epanechnikov);
  EXPECT_EQ(e.radius, 0.05f);
  EXPECT_NEAR(e.found, 78.5, 5.0);
  EXPECT_NEAR(e.irradiance.x, 1.0, 0.05);
}

TEST(PhotonEstimate, LeavesOutPhotonsFromBehindAndOnSurfacesFacingAway) {
  const Rgb power(1e-4f);
  const PhotonMap fromBelow(uniformField(0.01f, 0.2f, power, {0, 1, 0}, {0, -1, 0}));
  const PhotonEstimate behind = fromBelow.irradiance({0, 0, 0}, {0, 1, 0}, 50, 1.0f, PhotonFilter::Cone);
  EXPECT_EQ(behind.found, 50);
  EXPECT_EQ(behind.used, 0);
  EXPECT_EQ(behind.irradiance.x, 0.0f);
  // The same photons seen from below: all of them count.
  EXPECT_EQ(fromBelow.irradiance({0, 0, 0}, {0, -1, 0}, 50, 1.0f, PhotonFilter::Cone).used, 50);
  // A wall (normal +x) whose photons arrive from +x: near a floor point they are found but
  // not used (their normal disagrees).
  std::vector<Photon> wall;
  for (int i = 0; i < 100; ++i)
    wall.push_back({{0.0f, 0.001f * float(i), 0.0f}, power, encodeUnitVector({-1, 0, 0}), encodeUnitVector({1, 0, 0})});
  const PhotonMap wallMap(std::move(wall));
  EXPECT_EQ(wallMap.irradiance({0.01f, 0, 0}, {0, 1, 0}, 20, 1.0f, PhotonFilter::Cone).used, 0);
}

TEST(PhotonEstimate, EmptyMapGivesNothing) {
  const PhotonMap map;
  EXPECT_EQ(map.size(), 0u);
  const PhotonEstimate e = map.irradiance({0, 0, 0}, {0, 1, 0}, 50, 1.0f, PhotonFilter::Cone);
  EXPECT_EQ(e.found, 0);
  EXPECT_EQ(e.irradiance.x, 0.0f);
}

TEST(PhotonEstimate, UnitVectorsRoundTripWithin1e4) {
  RandomStream rng(7, 0, 0);
  for (int i = 0; i < 10000; ++i) {
    const Vec2 u = rng.next2D();
    const float z = 1 - 2 * u.x, r = std::sqrt(std::max(0.0f, 1 - z * z)), phi = 2 * kPi * u.y;
    const Vec3 v{r * std::cos(phi), r * std::sin(phi), z};
    // The chord: the angle between them in radians, for so small an angle.
    EXPECT_LT(length(decodeUnitVector(encodeUnitVector(v)) - v), 1e-4f) << v.x << " " << v.y << " " << v.z;
  }
  for (const Vec3 axis : {Vec3{1, 0, 0}, Vec3{0, -1, 0}, Vec3{0, 0, -1}})
    EXPECT_LT(length(decodeUnitVector(encodeUnitVector(axis)) - axis), 1e-4f);
}

}  // namespace
}  // namespace twopass
