// The light list: powers, choice by power (particles) and by irradiance at the point (next
// events), NEE pdfs, emission sampling for particles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/rng.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"
#include "scene/scene_builder.h"

namespace twopass {
namespace {

Material emitter(Rgb radiance, bool doubleSided = false) {
  Material m;
  m.baseColor = Rgb(0.0f);
  m.emission = radiance;
  m.doubleSided = doubleSided;
  return m;
}

// Floor (non-emissive) at y = 0 and a 1 x 2 emitter at y = 1 facing down over the corner
// at the origin (Howell's configuration).
SceneDescription howellScene(float radiance, bool doubleSided = false) {
  SceneDescription d;
  addQuad(d, {-1, 0, -1}, {-1, 0, 3}, {2, 0, 3}, {2, 0, -1}, addMaterial(d, Material{}), "floor");
  addQuad(d, {1, 1, 0}, {1, 1, 2}, {0, 1, 2}, {0, 1, 0}, addMaterial(d, emitter(Rgb(radiance), doubleSided)), "lamp");
  return d;
}

// The next-event estimate of the irradiance at `reference` on a surface facing `normal` from
// n samples, with how many samples failed (pdf 0) and how many area-light samples' pdf
// disagreed with pdfDirect.
struct NextEventIrradiance {
  double irradiance = 0;
  int failed = 0, pdfMismatches = 0, deltaSamples = 0;
};
NextEventIrradiance estimateIrradiance(const LightSampler& lights, Vec3 reference, Vec3 normal, uint64_t seed, int n) {
  NextEventIrradiance e;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(seed, uint64_t(i), 0);
    const DirectLightSample s = lights.sampleDirect(reference, rng.next1D(), rng.next2D());
    if (!(s.pdf > 0.0f)) {
      ++e.failed;
      continue;
    }
    if (s.isDelta) {
      ++e.deltaSamples;
    } else if (!(std::fabs(lights.pdfDirect(lights.lights()[s.light].index, reference, s.position) - s.pdf) <=
                 1e-4f * s.pdf)) {
      ++e.pdfMismatches;
    }
    e.irradiance += s.radiance.x * std::max(0.0f, dot(normal, s.direction)) / s.pdf;
  }
  e.irradiance /= n;
  return e;
}

TEST(LightSampler, TrianglePowersArePiLATimesSides) {
  const RenderScene one(howellScene(3.0f, false));
  const LightSampler a(one);
  ASSERT_EQ(a.lightCount(), 2u);  // the lamp's two triangles; the floor does not emit
  EXPECT_NEAR(a.totalPower().x, kPi * 3.0f * 2.0f, 1e-4f);
  EXPECT_EQ(a.lightOfTriangle(0), -1);
  EXPECT_GE(a.lightOfTriangle(2), 0);
  const RenderScene two(howellScene(3.0f, true));
  EXPECT_NEAR(LightSampler(two).totalPower().x, 2 * kPi * 3.0f * 2.0f, 1e-4f);
}

TEST(LightSampler, PunctualPowers) {
  SceneDescription d = howellScene(0.0f);  // geometry only, no emission
  PunctualLight point;
  point.kind = PunctualKind::Point;
  point.intensity = Rgb(2.0f);
  PunctualLight spot;
  spot.kind = PunctualKind::Spot;
  spot.intensity = Rgb(1.0f);
  spot.innerConeAngle = 0.3f;
  spot.outerConeAngle = 0.6f;
  PunctualLight sun;
  sun.kind = PunctualKind::Directional;
  sun.intensity = Rgb(5.0f);
  d.lights = {point, spot, sun};
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  ASSERT_EQ(lights.lightCount(), 3u);
  EXPECT_NEAR(lights.lights()[0].power.x, 8.0f * kPi, 1e-4f);
  // Exact integral of the squared ramp: 2 pi (1 - cos inner + (cos inner - cos outer) / 3).
  const double spotSolidAngle = 2 * kPi * (1 - std::cos(0.3) + (std::cos(0.3) - std::cos(0.6)) / 3);
  EXPECT_NEAR(lights.lights()[1].power.x, spotSolidAngle, 1e-5);
  // Numerically: integral of the falloff over the sphere.
  double integral = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double c = -1 + 2 * (i + 0.5) / n;
    integral += LightSampler::spotFalloff(float(c), std::cos(0.3f), std::cos(0.6f)) * 2 * kPi * 2.0 / n;
  }
  EXPECT_NEAR(integral, spotSolidAngle, 1e-4);
  // Directional: E times a disk at least as large as the scene's bounding sphere.
  const double halfDiagonal = 0.5 * length(scene.bounds().diagonal());
  const double radius = std::sqrt(lights.lights()[2].power.x / (5.0 * kPi));
  EXPECT_GE(radius, halfDiagonal);
  EXPECT_LE(radius, 1.02 * halfDiagonal + 0.01);
}

TEST(LightSampler, ParticlesChooseLightsInProportionToPower) {
  SceneDescription d = howellScene(1.0f);
  PunctualLight point;
  point.kind = PunctualKind::Point;
  point.position = {0.5f, 0.5f, 0.5f};
  point.intensity = Rgb(0.5f);  // 2 pi W against the lamp's 2 pi W
  d.lights = {point};
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  ASSERT_EQ(lights.lightCount(), 3u);
  EXPECT_NEAR(lights.selectionProbability(2), 0.5f, 1e-6f);
  EXPECT_NEAR(lights.selectionProbability(0) + lights.selectionProbability(1), 0.5f, 1e-6f);
  int pointChosen = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(1, uint64_t(i), 0);
    pointChosen += lights.sampleEmission(rng.next1D(), rng.next2D(), rng.next2D()).light == 2;
  }
  EXPECT_NEAR(double(pointChosen) / n, 0.5, 0.005);
}

// Two equal lamps, one 0.5 m above a point and one 3 m away: by power each would get half of
// the samples; next-event estimation gives the near one about its share of the irradiance
// (A cos / d^2 from the centroids: 36 times the far one's) and stays unbiased.
TEST(LightSampler, NextEventEstimationChoosesByIrradianceAtThePoint) {
  SceneDescription d;
  const uint32_t lamp = addMaterial(d, emitter(Rgb(1.0f)));
  // Both face down (-y), as the Howell lamp.
  addQuad(d, {0.1f, 0.5f, -0.1f}, {0.1f, 0.5f, 0.1f}, {-0.1f, 0.5f, 0.1f}, {-0.1f, 0.5f, -0.1f}, lamp, "near");
  addQuad(d, {3.1f, 3.0f, -0.1f}, {3.1f, 3.0f, 0.1f}, {2.9f, 3.0f, 0.1f}, {2.9f, 3.0f, -0.1f}, lamp, "far");
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  ASSERT_EQ(lights.lightCount(), 4u);
  const Vec3 reference{0, 0, 0};
  double nearShare = 0;
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(lights.selectionProbability(i), 0.25f, 1e-6f);
    ASSERT_LT(scene.triangleNormal(lights.lights()[i].index).y, 0.0f);
    if (lights.lights()[i].index < 2) nearShare += lights.directSelectionProbability(i, reference);
  }
  // The far lamp's centroid is sqrt(18) m away at cos 3 / sqrt(18): 0.2^2 * cos / d^2 against
  // 0.04 / 0.25 for the near one; a fifth of the choice is even over the four triangles.
  const double far = 0.04 * (3.0 / std::sqrt(18.0)) / 18.0, near = 0.04 / 0.25;
  const double even = LightSampler::kEvenShare;
  EXPECT_NEAR(nearShare, (1 - even) * near / (near + far) + even / 2, 1e-3);
  // Unbiased: the irradiance of a unit-radiance square of side 0.2 at 0.5 m plus the far one.
  const NextEventIrradiance e = estimateIrradiance(lights, reference, {0, 1, 0}, 3, 200000);
  EXPECT_EQ(e.failed, 0);
  EXPECT_EQ(e.pdfMismatches, 0);
  double sum = 0;
  // Numerically, by the midpoint rule over both squares (E = L integral cos cos' / d^2 dA).
  const int m = 400;
  for (const Vec3 centre : {Vec3{0, 0.5f, 0}, Vec3{3, 3, 0}})
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const Vec3 q = centre + Vec3{-0.1f + 0.2f * (a + 0.5f) / m, 0, -0.1f + 0.2f * (b + 0.5f) / m};
        const double d2 = lengthSquared(q), cosine = q.y / std::sqrt(d2);
        sum += cosine * cosine / d2 * (0.04 / (m * m));
      }
  EXPECT_NEAR(e.irradiance, sum, 0.003 * sum);
}

// A sun a thousand times stronger than a small lamp by the irradiance estimate (which knows
// no visibility) still leaves the lamp the even share of the choice: where the sun is
// shadowed the lamp's samples are not rare fireflies.
TEST(LightSampler, AWeakLampKeepsItsEvenShareBesideTheSun) {
  SceneDescription d;
  const uint32_t lamp = addMaterial(d, emitter(Rgb(1.0f)));
  addQuad(d, {0.01f, 1.0f, -0.01f}, {0.01f, 1.0f, 0.01f}, {-0.01f, 1.0f, 0.01f}, {-0.01f, 1.0f, -0.01f}, lamp, "lamp");
  PunctualLight sun;
  sun.kind = PunctualKind::Directional;
  sun.direction = {0, -1, 0};
  sun.intensity = Rgb(1000.0f);
  d.lights = {sun};
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  ASSERT_EQ(lights.lightCount(), 3u);
  const Vec3 below{0, 0, 0};
  double lampShare = 0;
  for (uint32_t i = 0; i < 2; ++i) lampShare += lights.directSelectionProbability(i, below);
  const double estimate = 4e-4 / (4e-4 + 1000);  // the lamp's share by the estimate alone
  EXPECT_NEAR(lampShare, (1 - LightSampler::kEvenShare) * estimate + LightSampler::kEvenShare * 2 / 3, 1e-4);
  EXPECT_NEAR(lampShare + lights.directSelectionProbability(2, below), 1.0, 1e-6);
  // Above the lamp its back faces the point: the sun takes everything.
  EXPECT_EQ(lights.directSelectionProbability(0, {0, 2, 0}), 0.0f);
  EXPECT_NEAR(lights.directSelectionProbability(2, {0, 2, 0}), 1.0f, 1e-6f);
}

// A point light beside the Howell lamp: next-event estimation weighs both at the point (the
// lamp by its irradiance estimate, the point light by I / d^2) and the sum stays unbiased.
TEST(LightSampler, NextEventEstimationWeighsPunctualAndAreaLightsTogether) {
  const float radiance = 2.0f;
  SceneDescription d = howellScene(radiance);
  PunctualLight point;
  point.kind = PunctualKind::Point;
  point.position = {0.5f, 0.5f, 0.5f};
  point.intensity = Rgb(0.5f);
  d.lights = {point};
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  ASSERT_EQ(lights.lightCount(), 3u);
  const Vec3 reference{0, 0, 0};
  // Its weight 0.5 / 0.75 against the lamp's (two triangles of 1 m^2 at distances of about 1.1 m).
  EXPECT_GT(lights.directSelectionProbability(2, reference), 0.2f);
  EXPECT_LT(lights.directSelectionProbability(2, reference), 0.8f);
  const NextEventIrradiance e = estimateIrradiance(lights, reference, {0, 1, 0}, 4, 200000);
  EXPECT_EQ(e.failed, 0);
  EXPECT_EQ(e.pdfMismatches, 0);
  EXPECT_GT(e.deltaSamples, 0);
  const double expected = kPi * radiance * 0.167375 + 0.5 * (0.5 / std::sqrt(0.75)) / 0.75;
  EXPECT_NEAR(e.irradiance, expected, 0.005 * expected);
}

// Above kMaxWeightedLights lights the per-point weights would cost a pass over all of them
// at every shading point: next-event estimation then chooses by power.
TEST(LightSampler, ManyLightsAreChosenByPowerForNextEvents) {
  SceneDescription d;
  const uint32_t lamp = addMaterial(d, emitter(Rgb(1.0f)));
  for (int i = 0; i < 40; ++i) {
    const float x = 0.3f * float(i);
    addQuad(d, {x, 1, 0}, {x, 1, 0.1f}, {x + 0.1f, 1, 0.1f}, {x + 0.1f, 1, 0}, lamp, "lamp");
  }
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  ASSERT_GT(lights.lightCount(), LightSampler::kMaxWeightedLights);
  for (uint32_t i = 0; i < lights.lightCount(); ++i)
    EXPECT_EQ(lights.directSelectionProbability(i, {0, 0, 0}), lights.selectionProbability(i));
}

TEST(LightSampler, SampleAndPdfAgreeAndIrradianceMatchesHowell) {
  const float radiance = 2.0f;
  const RenderScene scene(howellScene(radiance));
  const LightSampler lights(scene);
  const NextEventIrradiance e = estimateIrradiance(lights, {0, 0, 0}, {0, 1, 0}, 2, 200000);
  EXPECT_EQ(e.failed, 0);
  EXPECT_EQ(e.pdfMismatches, 0);
  EXPECT_EQ(e.deltaSamples, 0);
  const double expected = kPi * radiance * 0.167375;
  EXPECT_NEAR(e.irradiance, expected, 0.005 * expected);
}

// Next to an emitter's edge on a perpendicular surface (a window pane and its reveal), where
// the emitter fills almost half of the hemisphere at grazing angles: next-event estimation
// must give Lambert's polygon irradiance E = L / 2 sum_k theta_k (n . u_k) there too.
TEST(LightSampler, IrradianceNextToAnEmittersEdgeMatchesLambertsFormula) {
  const float radiance = 1.0f;
  SceneDescription d;
  // The pane: x, y in [0, 1] at z = 0, facing +z. The reveal: the plane y = 0, facing +y.
  const Vec3 corners[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  addQuad(d, corners[0], corners[1], corners[2], corners[3], addMaterial(d, emitter(Rgb(radiance))), "pane");
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  const Vec3 normal{0, 1, 0};
  for (const float height : {0.2f, 0.02f, 0.002f}) {
    const Vec3 p{0.5f, 0.0f, height};
    double lambert = 0;
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = corners[k] - p, b = corners[(k + 1) % 4] - p;
      const double theta = std::acos(std::clamp(double(dot(normalize(a), normalize(b))), -1.0, 1.0));
      lambert += theta * dot(normal, normalize(cross(a, b)));
    }
    lambert = std::fabs(lambert) * radiance / 2;
    double irradiance = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
      RandomStream rng(3, uint64_t(i), 0);
      const DirectLightSample s = lights.sampleDirect(p, rng.next1D(), rng.next2D());
      if (!(s.pdf > 0.0f)) continue;
      irradiance += s.radiance.x * std::max(0.0f, dot(normal, s.direction)) / s.pdf;
    }
    irradiance /= n;
    std::printf("height %.3f: next-event estimate %.5f, Lambert %.5f\n", height, irradiance, lambert);
    EXPECT_NEAR(irradiance, lambert, 0.005 * lambert) << "height " << height;
  }
}

// A shadow ray towards a sampled point of an emitter must not be blocked by that emitter:
// with nothing else in the scene, every sample is visible. Metres from a window, rounding of
// t along the segment used to put the emitter at t <= 1 for a share of the samples, in
// streaks (a wall 4 m away rendered up to 2x too dark, and every method's direct light
// with it).
TEST(LightSampler, ShadowRaysDoNotHitTheEmitterTheyAimAt) {
  SceneDescription d;
  addQuad(d, {1.1f, 1.05f, -0.25f}, {2.3f, 1.05f, -0.25f}, {2.3f, 2.15f, -0.25f}, {1.1f, 2.15f, -0.25f},
          addMaterial(d, emitter(Rgb(1.0f))), "pane");
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  int blocked = 0, tested = 0;
  for (const float x : {0.2f, 0.8f, 1.7f, 2.6f, 3.2f, 4.0f})
    for (const float z : {0.5f, 3.8f, 12.0f})
      for (int i = 0; i < 4000; ++i) {
        RandomStream rng(7, uint64_t(i), 0);
        const Vec3 p{x, 1.3f, z};
        const DirectLightSample s = lights.sampleDirect(p, rng.next1D(), rng.next2D());
        if (!(s.pdf > 0.0f)) continue;
        ++tested;
        blocked += scene.occluded(shadowRayTowards(scene, lights, p, s)) ? 1 : 0;
      }
  EXPECT_GT(tested, 60000);
  EXPECT_EQ(blocked, 0) << "of " << tested << " shadow rays";
}

TEST(LightSampler, OneSidedEmittersAreDarkFromBehind) {
  const RenderScene scene(howellScene(2.0f));
  const LightSampler lights(scene);
  const uint32_t lampTriangle = 2;
  EXPECT_EQ(lights.emittedRadiance(lampTriangle, {0, -1, 0}).x, 2.0f);
  EXPECT_EQ(lights.emittedRadiance(lampTriangle, {0, 1, 0}).x, 0.0f);
  EXPECT_EQ(lights.pdfDirect(lampTriangle, {0.5f, 3, 0.5f}, {0.5f, 1, 0.5f}), 0.0f);
  const DirectLightSample above = lights.sampleDirect({0.5f, 3, 0.5f}, 0.3f, {0.4f, 0.4f});
  EXPECT_EQ(above.pdf, 0.0f);
  EXPECT_EQ(lights.emittedRadiance(0, {0, 1, 0}).x, 0.0f);  // the floor does not emit
}

TEST(LightSampler, TriangleEmissionIsUniformAndCosineDistributed) {
  const RenderScene scene(howellScene(1.0f, true));
  const LightSampler lights(scene);
  double meanCos = 0;
  int downwards = 0, nearHalf = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(3, uint64_t(i), 0);
    const EmissionSample e = lights.sampleEmission(rng.next1D(), rng.next2D(), rng.next2D());
    ASSERT_NEAR(e.power.x, lights.totalPower().x, 1e-3f);  // one light type: equal power
    ASSERT_GT(dot(e.normal, e.direction), 0.0f);
    ASSERT_NEAR(e.position.y, 1.0f, 1e-6f);
    meanCos += dot(e.normal, e.direction);
    downwards += e.direction.y < 0;
    nearHalf += e.position.z < 1.0f;
  }
  EXPECT_NEAR(meanCos / n, 2.0 / 3.0, 0.003);  // cosine lobe: E[cos] = 2/3
  EXPECT_NEAR(double(downwards) / n, 0.5, 0.005);  // double-sided: both sides
  EXPECT_NEAR(double(nearHalf) / n, 0.5, 0.005);   // uniform over the area
}

TEST(LightSampler, SpotEmissionFollowsTheFalloff) {
  SceneDescription d = howellScene(0.0f);
  PunctualLight spot;
  spot.kind = PunctualKind::Spot;
  spot.position = {0, 5, 0};
  spot.direction = normalize(Vec3(0.2f, -1, 0.1f));
  spot.intensity = Rgb(1.0f);
  spot.innerConeAngle = 0.2f;
  spot.outerConeAngle = 0.5f;
  d.lights = {spot};
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  const float ci = std::cos(0.2f), co = std::cos(0.5f);
  // Histogram of cos(angle to axis) in 10 bins over [cos outer, 1] against the falloff integral.
  const int bins = 10, n = 200000;
  std::vector<double> counts(bins, 0.0);
  for (int i = 0; i < n; ++i) {
    RandomStream rng(4, uint64_t(i), 0);
    const EmissionSample e = lights.sampleEmissionFrom(0, rng.next2D(), rng.next2D());
    ASSERT_NEAR(e.power.x, lights.lights()[0].power.x, 1e-5f);
    const float c = dot(e.direction, spot.direction);
    ASSERT_GE(c, co - 1e-5f);
    counts[std::min(bins - 1, int((c - co) / (1 - co) * bins))] += 1;
  }
  for (int b = 0; b < bins; ++b) {
    double expected = 0;  // integral of the falloff over the bin (in cos), normalized
    const int steps = 1000;
    for (int k = 0; k < steps; ++k) {
      const float c = co + (1 - co) * (b + (k + 0.5f) / steps) / bins;
      expected += LightSampler::spotFalloff(c, ci, co) * (1 - co) / bins / steps;
    }
    expected *= 2 * kPi / lights.lights()[0].power.x * n;
    EXPECT_NEAR(counts[b], expected, 5 * std::sqrt(expected) + 1) << "bin " << b;
  }
}

TEST(LightSampler, DirectionalEmissionDeliversIrradianceTimesArea) {
  // A 1 x 1 square facing the sun inside a larger scene: the particles hitting it carry E A.
  SceneDescription d;
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, addMaterial(d, Material{}), "target");
  addQuad(d, {-3, -3, -2}, {3, -3, -2}, {3, 3, -2}, {-3, 3, -2}, addMaterial(d, Material{}), "far");
  PunctualLight sun;
  sun.kind = PunctualKind::Directional;
  sun.direction = {0, 0, -1};
  sun.intensity = Rgb(4.0f);
  d.lights = {sun};
  const RenderScene scene(std::move(d));
  const LightSampler lights(scene);
  double delivered = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(5, uint64_t(i), 0);
    const EmissionSample e = lights.sampleEmissionFrom(0, rng.next2D(), rng.next2D());
    ASSERT_EQ(e.direction, sun.direction);
    const auto hit = scene.intersect({e.position, e.direction});
    if (hit && hit->triangle < 2) delivered += e.power.x / n;
  }
  EXPECT_NEAR(delivered, 4.0, 0.04 * 4.0);
}

TEST(LightSampler, SceneWithoutLights) {
  const RenderScene scene(howellScene(0.0f));
  const LightSampler lights(scene);
  EXPECT_EQ(lights.lightCount(), 0u);
  EXPECT_EQ(lights.sampleDirect({0, 0, 0}, 0.5f, {0.5f, 0.5f}).pdf, 0.0f);
}

}  // namespace
}  // namespace twopass
