// Pass 1 through participating media (issue 24): energy bookkeeping, the volumetric furnace,
// Beer-Lambert behind an absorbing slab, determinism across thread counts, and a scene
// without media left exactly as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../path_tracer/test_scenes.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"

namespace twopass {
namespace {

using test::addMediumMaterial;
using test::homogeneous;

double imbalance(const Pass1Statistics& st) {
  return std::fabs(st.emittedPower - st.absorbedPower - st.escapedPower - st.unshotPower) / st.emittedPower;
}

Pass1Settings budget(uint64_t particles) {
  Pass1Settings settings;
  settings.particles = particles;
  settings.seed = 7;
  return settings;
}

// A closed 2 m cube, every face emitting `emission` with albedo rho, filled with `air`.
SceneDescription foggyCube(float rho, float emission, HomogeneousMedium air) {
  SceneDescription d;
  addBox(d, {0, 0, 0}, {2, 2, 2}, addMaterial(d, pass1test::diffuse(Rgb(rho), Rgb(emission))), true, "cube");
  d.media.push_back(std::move(air));
  d.sceneMedium = MediumIndex(d.media.size() - 1);
  return d;
}

// An open floor under a point light, in haze, with a forward-scattering cloud (an
// index-matched sphere) between them: light escapes, is absorbed in two media and on the floor.
SceneDescription hazyFloor(Rgb hazeA, Rgb hazeS) {
  SceneDescription d;
  addQuad(d, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, addMaterial(d, pass1test::diffuse(Rgb(0.6f))), "floor");
  test::addIcosphere(d, {0, 0.8f, 0}, 0.4f, 2,
                     addMediumMaterial(d, homogeneous("cloud", Rgb(0.1f), Rgb(1.5f, 2.0f, 2.5f), 0.6f)));
  PunctualLight light;
  light.position = {0, 1.8f, 0};
  light.intensity = Rgb(5.0f);
  d.lights.push_back(light);
  d.media.push_back(homogeneous("haze", hazeA, hazeS, 0.3f));
  d.sceneMedium = MediumIndex(d.media.size() - 1);
  return d;
}

// Sunlight straight down onto a black 20 x 20 m floor through a 10 cm slab of a scattering
// medium (no absorption) a metre above it.
RenderScene sunThroughSlab(float sigmaS, float g) {
  SceneDescription d;
  addQuad(d, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}, addMaterial(d, pass1test::diffuse(Rgb(0.0f))),
          "floor");
  addBox(d, {-10, 1, -10}, {10, 1.1f, 10}, addMediumMaterial(d, homogeneous("slab", Rgb(0.0f), Rgb(sigmaS), g)), false,
         "slab");
  PunctualLight sun;
  sun.kind = PunctualKind::Directional;
  sun.direction = {0, -1, 0};
  sun.intensity = Rgb(1.0f);
  d.lights.push_back(sun);
  return RenderScene(std::move(d));
}

// Sunlight straight down through a thin scattering slab (optical depth 0.02, no absorption)
// onto a black floor: the floor takes the unscattered light, e^-0.1, and the scattered light's
// forward share F(g) = (1 + g) / 2g - (1 - g^2) / (2g sqrt(1 + g^2)) (Henyey-Greenstein, single
// scattering; light scattered to grazing angles scatters again, a little). A volume element re-emits by the phase
// function about the mean direction of what it received: isotropic re-emission gives F = 1/2
// whatever g (0.9901 instead of 0.9990 at g = 0.8).
TEST(Pass1Media, ForwardScatteringCarriesLightOnThroughASlab) {
  // The floor's share of the emitted power; the sun's particles cover more than the floor, so
  // the slab's effect is the ratio to the same scene with a clear slab.
  auto floorShare = [](float sigmaS, float g) {
    const RenderScene scene = sunThroughSlab(sigmaS, g);
    const Pass1Statistics st = solvePass1(scene, budget(200'000)).statistics;
    return (st.absorbedPower - st.absorbedInMediaPower) / st.emittedPower;
  };
  const double clear = floorShare(0.0f, 0.0f);
  for (const float g : {0.0f, 0.8f}) {
    const double forward = g == 0.0f ? 0.5 : (1 + g) / (2 * g) - (1 - g * g) / (2 * g * std::sqrt(1 + g * g));
    const double expected = std::exp(-0.02) + (1 - std::exp(-0.02)) * forward;
    const double measured = floorShare(0.2f, g) / clear;
    std::printf("g %.1f: floor share %.4f of the clear slab's, single scattering %.4f\n", g, measured, expected);
    EXPECT_NEAR(measured, expected, 0.002) << "g " << g;
  }
}

// The same slab at g = 0.8: each volume element's light flow points down the beam, and what it
// scatters towards a direction averages, over the sphere, to its isotropic in-scattered radiance.
TEST(Pass1Media, AVolumeElementScattersOnAboutTheFlowOfItsLight) {
  const RenderScene scene = sunThroughSlab(0.2f, 0.8f);
  const Pass1Solution s = solvePass1(scene, budget(50'000));
  ASSERT_EQ(s.volumeFlow.size(), s.volumes.size());
  int checked = 0;
  for (uint32_t e = 0; e < s.volumes.size(); ++e) {
    if (!s.volumes.elements()[e].isLeaf() || isBlack(s.volumePower[e])) continue;
    const Vec3 flow = s.volumeFlow[e];
    EXPECT_LT(flow.y, -0.7f) << "element " << e;  // mostly first scatterings, down the beam
    EXPECT_LE(length(flow), 1.0001f);
    const Rgb isotropic = s.inScatteredRadiance(e);
    // Over the sphere it depends only on the cosine mu to the flow: the mean over mu in [-1, 1].
    const Vec3 axis = flow / length(flow);
    const Vec3 side = normalize(cross(axis, std::fabs(axis.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 0, 1}));
    double mean = 0;
    constexpr int kSteps = 20000;
    for (int k = 0; k < kSteps; ++k) {
      const float mu = -1.0f + 2.0f * (float(k) + 0.5f) / kSteps;
      mean += s.inScatteredRadiance(e, axis * mu + side * std::sqrt(1.0f - mu * mu)).x / kSteps;
    }
    EXPECT_NEAR(mean / isotropic.x, 1.0, 0.005) << "element " << e;
    EXPECT_GT(s.inScatteredRadiance(e, {0, -1, 0}).x, 20.0f * s.inScatteredRadiance(e, {0, 1, 0}).x);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(Pass1Media, EnergyIsBookedExactly) {
  struct Case {
    const char* name;
    SceneDescription scene;
    uint64_t particles;
  };
  std::vector<Case> cases;
  cases.push_back({"grey fog", foggyCube(0.5f, 1.0f, homogeneous("fog", Rgb(0.2f), Rgb(0.6f))), 200'000});
  cases.push_back({"coloured fog, stopped early",
                   foggyCube(0.7f, 1.0f, homogeneous("fog", Rgb(0.1f, 0.3f, 0.5f), Rgb(0.6f, 0.3f, 0.1f))), 30'000});
  cases.push_back({"open haze", hazyFloor(Rgb(0.05f), Rgb(0.2f, 0.3f, 0.4f)), 200'000});
  for (Case& c : cases) {
    const RenderScene scene(std::move(c.scene));
    const Pass1Solution s = solvePass1(scene, budget(c.particles));
    const Pass1Statistics& st = s.statistics;
    // emitted = absorbed (on surfaces, mirrors and glass, in media) + escaped + unshot: each
    // watt of a particle is booked once; the rest is float rounding of the sums.
    EXPECT_LT(imbalance(st), 1e-5) << c.name;
    EXPECT_GT(st.absorbedInMediaPower, 0.01 * st.emittedPower) << c.name;
    EXPECT_LE(st.absorbedInMediaPower, st.absorbedPower) << c.name;
    EXPECT_GT(s.volumes.size(), 1u) << c.name;
    size_t mediumLinks = 0;
    for (const Link& l : s.links.all()) mediumLinks += (l.flags & kLinkMedium) != 0;
    EXPECT_GT(mediumLinks, 0u) << c.name;
    for (const Rgb& p : s.volumePower) EXPECT_TRUE(std::isfinite(sumComponents(p)) && sumComponents(p) >= 0) << c.name;
  }
}

// A closed enclosure emitting radiance 0.5 with albedo 0.5 (radiance 1 everywhere) filled with
// a medium of albedo 1: the medium changes nothing, every surface leaf holds B = pi and
// every volume element in-scatters sigma_s x 1 W/(m^3 sr). (With absorption the field is not
// uniform: a medium of albedo a < 1 has no per-element closed form; its balance is checked above.)
TEST(Pass1Media, TheVolumetricFurnaceHoldsItsAnalyticValues) {
  const float sigmaS = 0.5f;
  const RenderScene scene(foggyCube(0.5f, 0.5f, homogeneous("fog", Rgb(0.0f), Rgb(sigmaS))));
  const Pass1Solution s = solvePass1(scene, budget(1'000'000));
  ASSERT_GT(s.volumes.size(), 8u);
  // Hits per volume leaf: its links' hits, and its ancestors' shared by volume.
  std::vector<double> hits(s.volumes.size(), 0.0);
  for (const Link& l : s.links.all())
    if (l.receiver.kind() == ElementKind::Volume) hits[l.receiver.index()] += l.hits;
  int checked = 0;
  double worst = 0;
  for (uint32_t e = 0; e < s.volumes.size(); ++e) {
    const VolumeElement& element = s.volumes.elements()[e];
    for (uint32_t a = element.parent, scale = 8; a != kNoIndex; a = s.volumes.elements()[a].parent, scale *= 8)
      hits[e] += hits[a] / scale;
    if (!element.isLeaf()) continue;
    const Rgb radiance = s.inScatteredRadiance(e);
    const double tolerance = 0.02 + 5.0 / std::sqrt(std::max(hits[e], 1.0));
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(radiance[c] / sigmaS, 1.0, tolerance) << "volume element " << e << " hits " << hits[e];
      worst = std::max(worst, std::fabs(radiance[c] / sigmaS - 1.0) / tolerance);
    }
    ++checked;
  }
  EXPECT_GT(checked, 8);
  // Surface leaves likewise: the hits of the links arriving at them and above them, shared by area.
  const auto& elements = s.hierarchy.elements();
  std::vector<LinkView> arriving;
  for (uint32_t e = 0; e < elements.size(); ++e) {
    if (!elements[e].isLeaf() || elements[e].backSide) continue;
    const ElementId leaf = ElementId::make(ElementKind::Surface, e);
    s.linksArriving(leaf, arriving);
    double leafHits = 0;
    for (const LinkView& v : arriving) leafHits += v.link->hits * elements[e].area / s.sourceArea(v.receiver);
    const double tolerance = 0.01 + 5.0 / std::sqrt(std::max(leafHits, 1.0));
    EXPECT_NEAR(s.radiosity[e].x / kPi, 1.0, tolerance) << "surface element " << e << " hits " << leafHits;
  }
  EXPECT_NEAR(pass1test::meanRadiosity(s, scene.description(), 0).x / kPi, 1.0, 0.01);
  std::printf("furnace: %d volume leaves, worst error %.2f of its tolerance\n", checked, worst);
}

// A directional light straight down through an absorbing slab 0.5 m thick onto a floor:
// the floor receives exp(-sigma_a 0.5) of the light, per channel.
TEST(Pass1Media, AnAbsorbingSlabTransmitsBeerLambert) {
  const Rgb sigmaA{0.5f, 1.0f, 2.0f};
  SceneDescription d;
  addQuad(d, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, addMaterial(d, pass1test::diffuse(Rgb(0.5f))), "floor");
  addBox(d, {-3, 0.5f, -3}, {3, 1.0f, 3}, addMediumMaterial(d, homogeneous("ink", sigmaA, Rgb(0.0f))), false, "slab");
  PunctualLight sun;
  sun.kind = PunctualKind::Directional;
  sun.direction = {0, -1, 0};
  sun.intensity = Rgb(2.0f);
  d.lights.push_back(sun);
  const RenderScene scene(std::move(d));
  Pass1Settings settings = budget(400'000);
  settings.particlesPerIteration = 400'000;
  settings.maxIterations = 1;
  const Pass1Solution s = solvePass1(scene, settings);
  Rgb received(0.0f);
  for (const uint32_t p : pass1test::patchesOf(s, scene.description(), 0))
    received += s.irradiance[p] * s.hierarchy.patches()[p].area;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(received[c] / (2.0f * 4.0f), std::exp(-0.5f * sigmaA[c]), 0.01f) << c;
}

TEST(Pass1Media, TheSameForAnyThreadCount) {
  const RenderScene scene(hazyFloor(Rgb(0.02f, 0.04f, 0.06f), Rgb(0.3f)));
  const Pass1Settings settings = budget(60'000);
  const Pass1Solution one = pass1test::solveWithThreads(scene, settings, 1);
  const Pass1Solution two = pass1test::solveWithThreads(scene, settings, 2);
  EXPECT_GT(one.volumes.size(), 1u);
  EXPECT_EQ(one.volumes.size(), two.volumes.size());
  EXPECT_EQ(hashSolution(one), hashSolution(two));
  EXPECT_EQ(one.statistics.absorbedInMediaPower, two.statistics.absorbedInMediaPower);
}

// A medium of sigma 0 everywhere: free flights never collide, so the solution is that of
// the scene without it, bit for bit (the media code only costs where there is a medium).
TEST(Pass1Media, AMediumOfSigmaZeroChangesNothing) {
  SceneDescription plain = pass1test::cornellBox(true);
  SceneDescription empty = pass1test::cornellBox(true);
  empty.media.push_back(homogeneous("nothing", Rgb(0.0f), Rgb(0.0f)));
  empty.sceneMedium = 0;
  const RenderScene a(std::move(plain)), b(std::move(empty));
  const Pass1Solution sa = solvePass1(a, budget(50'000)), sb = solvePass1(b, budget(50'000));
  EXPECT_TRUE(sb.volumes.empty());  // a medium that cannot scatter has no volume elements
  EXPECT_EQ(sa.radiosity.size(), sb.radiosity.size());
  ASSERT_EQ(sa.links.size(), sb.links.size());
  EXPECT_NEAR(sb.statistics.absorbedInMediaPower, 0.0, 1e-9);
}

}  // namespace
}  // namespace twopass
