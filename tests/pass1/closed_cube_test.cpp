// Pass 1 in bright closed rooms (issue 22): a closed 2 m cube, each face two triangles,
// every face emitting radiance 1 with albedo rho, single- or double-sided: radiance
// 1 / (1 - rho) everywhere (REFERENCES.md, white furnace). The incremental phase takes the
// number of steps the albedo needs (ln(0.001) / ln(rho): 10 at 0.5, 31 at 0.8, 66 at 0.9,
// 135 at 0.95) within the particle budget, whatever the budget's size; the first-pass image
// from the centre then shows the exact answer. Before, the budget's split ran out after a
// fixed number of steps (rho 0.9: 16 steps, 18.5% unshot at 1M, 10M or 20M particles, the
// first-pass image 17% dark; rho 0.95: 10 steps, 60% unshot).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "../path_tracer/test_scenes.h"
#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass {
namespace {

SceneDescription closedCube(float rho, bool doubleSided) {
  SceneDescription d;
  Material m = pass1test::diffuse(Rgb(rho), Rgb(1.0f));
  m.doubleSided = doubleSided;
  addBox(d, {0, 0, 0}, {2, 2, 2}, addMaterial(d, m), true, "cube");
  return d;
}

// The incremental steps the stop (Pass1Settings::incrementalUnshotFraction, of the emitted
// power and of all reflected so far) takes when each multiplies the unshot power by rho and
// the first leaves `first` of the emitted power (rho single-sided; rho / 2 double-sided,
// where the outer faces' half of the emission escapes at once).
uint32_t expectedIncrementalSteps(double rho, double first, double target) {
  double u = first, reflected = first;
  uint32_t steps = 1;
  while (!(u < target && u < target * reflected)) {
    u *= rho;
    reflected += u;
    ++steps;
  }
  return steps;
}

// Area-weighted mean radiosity (red) of the front (inner) leaves.
double meanInnerRadiosity(const Pass1Solution& s) {
  double sum = 0, area = 0;
  const auto& elements = s.hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && !elements[e].backSide) {
      sum += double(elements[e].area) * s.radiosity[e].x;
      area += elements[e].area;
    }
  return sum / area;
}

// Mean of the first-pass image (red) over six 90-degree views from the centre, one per face:
// every direction once.
double meanOfSixViews(const RenderScene& scene, const Pass1Solution& s) {
  const Vec3 centre(1, 1, 1);
  const Vec3 forwards[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const Vec3 ups[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}, {0, 1, 0}};
  FirstPassImageSettings image;
  image.width = image.height = 24;
  image.samplesPerPixel = 4;
  double sum = 0;
  for (int v = 0; v < 6; ++v) {
    const RenderedImage result =
        renderFirstPassImage(scene, s, test::lookAt(centre, forwards[v], ups[v], float(kPi / 2)), image);
    const ImageLayer* beauty = result.findLayer("");
    for (size_t i = 0; i < beauty->pixels.size(); i += 4) sum += beauty->pixels[i];
  }
  return sum / (6.0 * image.width * image.height);
}

struct CubeCase {
  float albedo;
  bool doubleSided;
};

class ClosedCube : public ::testing::TestWithParam<CubeCase> {};

TEST_P(ClosedCube, Pass1FinishesWithinItsBudgetAndTheFirstPassIsExact) {
  const auto [rho, doubleSided] = GetParam();
  const RenderScene scene(closedCube(rho, doubleSided));
  Pass1Settings settings;  // the defaults: 1M particles
  const Pass1Solution s = solvePass1(scene, settings);
  const Pass1Statistics& st = s.statistics;
  const double exact = 1.0 / (1.0 - rho), target = settings.incrementalUnshotFraction;
  // The emitted power the inside receives: all of it single-sided, half double-sided.
  const double inside = doubleSided ? 0.5 : 1.0;

  // The incremental phase reached its stop, took the steps the albedo asks for (+-2: the
  // double-sided emission's split between the sides is sampled) and left the budget room for
  // regular steps.
  EXPECT_LT(st.unshotFraction, target);
  EXPECT_LE(st.particles, settings.particles);
  EXPECT_GT(st.iterations, st.incrementalIterations);
  EXPECT_NEAR(double(st.incrementalIterations), double(expectedIncrementalSteps(rho, rho * inside, target)), 2.0);
  EXPECT_NEAR(st.unshotDecay, rho, 0.01);

  // The light still missing: the last unshot power U was added to B but not its later
  // bounces, U rho / (1 - rho) of the inside's exact total Phi_in / (1 - rho), i.e. a
  // relative rho U / Phi_in = rho x unshotFraction / inside (regular steps make up part of
  // it). In a closed room of one albedo every particle's power lands inside, so the
  // area-weighted mean has no noise beyond float sums (1e-4).
  const double missing = rho * st.unshotFraction / inside;
  const double mean = meanInnerRadiosity(s) / kPi;  // radiance
  EXPECT_LE(mean, exact * (1 + 1e-4));
  EXPECT_GE(mean, exact * (1 - missing - 1e-4));

  // The image: each face fills one of the six views exactly, so the faces weigh the same
  // and the noise between faces cancels as in the area mean; what is left is the noise of
  // where light lands within a face (weighted by solid angle, not area), at most that of a
  // face's mean. A face's share of N particles has relative variance (1 - 1/6) / (N / 6) =
  // 5 / N, carried into B with weight rho (the emission has no noise). Incremental steps
  // shoot N_k = scale x U_k / Phi particles, P_inc ~ scale / (1 - rho) in all, and add up to
  // sum rho^2 U_k^2 (5 / N_k) (1 - rho)^2 / Phi^2 = 5 rho^2 (1 - rho) / scale ~ 5 rho^2 / P_inc,
  // which counts with weight P_inc / P in the average with the regular steps; regular steps
  // of N_i particles, weights N_i / P, add 5 rho^2 P_reg / P^2. Every particle counts about
  // the same: sigma = rho sqrt(5 / P) = 0.21% at rho 0.95 and 1M particles (one face's mean
  // over 4 seeds: 0.17%), 3 sigma 0.65%. (The image minus the area mean: 0.00-0.03% here.)
  const double image = meanOfSixViews(scene, s);
  std::printf("rho %.2f %s: %u incremental of %u iterations, %llu particles, unshot %.4f%%, decay %.4f, "
              "area mean %+.4f%%, image %+.4f%%\n",
              rho, doubleSided ? "double-sided" : "single-sided", st.incrementalIterations, st.iterations,
              (unsigned long long)st.particles, 100 * st.unshotFraction, st.unshotDecay, 100 * (mean / exact - 1),
              100 * (image / exact - 1));
  EXPECT_NEAR(image, exact, exact * (missing + 3 * rho * std::sqrt(5.0 / double(settings.particles))));
}

INSTANTIATE_TEST_SUITE_P(Albedos, ClosedCube,
                         ::testing::Values(CubeCase{0.5f, false}, CubeCase{0.8f, false}, CubeCase{0.9f, false},
                                           CubeCase{0.95f, false}, CubeCase{0.5f, true}, CubeCase{0.8f, true},
                                           CubeCase{0.9f, true}, CubeCase{0.95f, true}),
                         [](const ::testing::TestParamInfo<CubeCase>& info) {
                           return "rho" + std::to_string(int(std::lround(100 * info.param.albedo))) +
                                  (info.param.doubleSided ? "_double_sided" : "_single_sided");
                         });

// The incremental phase at albedo 0.95 single-sided: each step leaves rho of the unshot
// power (exactly, up to float sums: every particle's power lands inside, on the one
// albedo), so it takes ceil(ln(0.001) / ln(0.95)) = 135 steps at any budget that holds that
// many steps of the smallest size (1,000), from 150k particles (all of them its own) to
// 2M (at most three quarters its own, the rest for regular steps).
TEST(ClosedCubeIncremental, StepsFollowTheAlbedoNotTheBudget) {
  const double rho = 0.95;
  const RenderScene scene(closedCube(float(rho), false));
  for (const uint64_t budget : {150'000ull, 2'000'000ull}) {
    Pass1Settings settings;
    settings.particles = budget;
    std::vector<double> unshot;
    std::vector<uint64_t> particles;
    std::vector<bool> incremental;
    const Pass1Solution s = solvePass1(scene, settings, {}, nullptr, [&](const Pass1Solution& now, uint32_t) {
      unshot.push_back(now.statistics.unshotFraction);
      particles.push_back(now.statistics.particles);
      incremental.push_back(now.statistics.incrementalIterations == now.statistics.iterations);
    });
    const Pass1Statistics& st = s.statistics;
    EXPECT_EQ(st.incrementalIterations, expectedIncrementalSteps(rho, rho, settings.incrementalUnshotFraction))
        << budget;
    EXPECT_LT(st.unshotFraction, settings.incrementalUnshotFraction) << budget;
    EXPECT_LE(st.particles, budget);
    ASSERT_EQ(unshot.size(), st.iterations);
    for (uint32_t k = 1; k < st.incrementalIterations; ++k) EXPECT_NEAR(unshot[k] / unshot[k - 1], rho, 1e-3) << k;
    const uint64_t incrementalParticles = particles[st.incrementalIterations - 1];
    std::printf("budget %llu: %u incremental steps took %llu particles (first %llu), %u regular the rest\n",
                (unsigned long long)budget, st.incrementalIterations, (unsigned long long)incrementalParticles,
                (unsigned long long)particles[0], st.iterations - st.incrementalIterations);
    // Within the phase's share of the budget when its smallest steps fit there (then regular
    // steps follow), else all of it (the smallest budget).
    if (budget >= 2 * 135'000) {
      EXPECT_LE(incrementalParticles, uint64_t(settings.incrementalParticleShare * double(budget)));
      EXPECT_GT(st.iterations, st.incrementalIterations);
    }
  }
}

// The library's high-albedo stress scene (scenes/stress/high-albedo/README.md): a closed
// room, every surface of albedo 0.95, lit by a 10.053 W lamp in the ceiling. Area-averaged
// irradiance Phi / ((1 - rho) S) = 2.793 W/m^2 (interreflected 2.653 plus direct 0.140),
// mean reflected radiance 0.845. Before the plan, pass 1 at 1M or 10M particles stopped
// after 10 incremental steps with 60% unshot and the first-pass image was 54% dark.
TEST(HighAlbedoStressScene, Pass1FinishesAndMatchesTheKnownMean) {
  const RenderScene scene(
      loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes/stress/high-albedo/high-albedo.gltf"));
  Pass1Settings settings;  // the defaults: 1M particles
  const Pass1Solution s = solvePass1(scene, settings);
  const Pass1Statistics& st = s.statistics;
  EXPECT_LT(st.unshotFraction, settings.incrementalUnshotFraction);
  EXPECT_LE(st.particles, settings.particles);
  EXPECT_GT(st.iterations, st.incrementalIterations);
  EXPECT_NEAR(st.unshotDecay, 0.95, 0.01);
  double weighted = 0, area = 0;
  const auto& elements = s.hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && !elements[e].backSide) {
      weighted += double(elements[e].area) * luminance(s.irradiance[e]);
      area += elements[e].area;
    }
  const double meanIrradiance = weighted / 72.0, exact = 10.053 * 0.95 / (0.05 * 72.0) + 10.053 / 72.0;
  // What arrived is what was absorbed (Phi minus the unshot and escaped power) over 1 - rho:
  // short by (U + escaped) / Phi of the exact mean, and no noise (one albedo, all power lands).
  const double missing = (st.unshotPower + st.escapedPower) / st.emittedPower;
  std::printf("high-albedo: %u incremental of %u iterations, unshot %.4f%%, escaped %.5f%%, area %.3f m^2, mean "
              "irradiance %.4f (exact %.4f, %+.3f%%), mean reflected radiance %.4f\n",
              st.incrementalIterations, st.iterations, 100 * st.unshotFraction, 100 * st.escapedPower / st.emittedPower,
              area, meanIrradiance, exact, 100 * (meanIrradiance / exact - 1), 0.95 * meanIrradiance / kPi);
  EXPECT_NEAR(area, 72.0, 1e-3);
  EXPECT_LE(meanIrradiance, exact * (1 + 2e-4));
  EXPECT_GE(meanIrradiance, exact * (1 - missing - 2e-4));
}

}  // namespace
}  // namespace twopass

namespace twopass {
namespace {

// Edges and corners (issue 22): the oracle pools light from near sources (the adjacent wall)
// in small elements and far light in large ones; spread uniformly, each level's pool put far
// light onto the edge strips near light already fills. Measured (rho 0.7, 1M particles,
// single-sided): leaves within 1/16 m of an edge +10%, 1/8 to 1/4 m -3.2%. With each hit
// counted in the leaf holding it (pass1_hmcr/deposit_mix.h): every strip within 0.4%.
// A strip holding a fraction f of the area gets about f N of the N particles' hits, so its
// mean has relative sigma rho sqrt((1 - f) / (f N)) at most (the emission has no noise).
TEST(ClosedCubeEdges, LeavesAlongEdgesAndCornersHoldTheExactRadiance) {
  const float rho = 0.7f;
  for (const bool doubleSided : {false, true}) {
    const RenderScene scene(closedCube(rho, doubleSided));
    Pass1Settings settings;  // the defaults: 1M particles
    const Pass1Solution s = solvePass1(scene, settings);
    const double exact = 1.0 / (1.0 - rho);
    const double missing = rho * s.statistics.unshotFraction / (doubleSided ? 0.5 : 1.0);
    // Strips by the distance of a leaf's centroid to the nearest edge of its face.
    const double bounds[4] = {0.0, 1.0 / 16, 1.0 / 4, 2.0};
    double sum[3] = {}, area[3] = {}, total = 0;
    const auto& elements = s.hierarchy.elements();
    for (uint32_t e = 0; e < elements.size(); ++e) {
      if (!elements[e].isLeaf() || elements[e].backSide) continue;
      const Vec3 c = s.hierarchy.elementCentroid(e), n = s.hierarchy.patches()[elements[e].patch].normal;
      double distance = 2;
      for (int axis = 0; axis < 3; ++axis)
        if (std::fabs(n[axis]) < 0.5f) distance = std::min({distance, double(c[axis]), 2.0 - double(c[axis])});
      int strip = 0;
      while (strip < 2 && distance >= bounds[strip + 1]) ++strip;
      sum[strip] += double(elements[e].area) * (1.0 + rho * s.irradiance[e].x / kPi);
      area[strip] += elements[e].area;
      total += elements[e].area;
    }
    for (int strip = 0; strip < 3; ++strip) {
      ASSERT_GT(area[strip], 0.0);
      const double f = area[strip] / total, mean = sum[strip] / area[strip];
      const double sigma = rho * std::sqrt((1 - f) / (f * double(settings.particles) * (doubleSided ? 0.5 : 1.0)));
      std::printf("%s, strip %.4f..%.4f m (%.1f%% of the area): %+.3f%% (sigma %.3f%%)\n",
                  doubleSided ? "double-sided" : "single-sided", bounds[strip], bounds[strip + 1], 100 * f,
                  100 * (mean / exact - 1), 100 * sigma);
      EXPECT_NEAR(mean / exact, 1.0 - missing / 2, missing / 2 + 4 * sigma) << strip;
    }
  }
}

}  // namespace
}  // namespace twopass
