// Smooth (Gouraud) shading of the pass-1 solution: the interpolated field is continuous
// across every leaf edge (T-junctions between levels included) and across the shared
// edges of neighbouring coplanar patches, and it keeps each patch's mean.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <tbb/task_arena.h>

#include "core/rng.h"
#include "pass1_hmcr/pass1_solver.h"
#include "../pass1/pass1_test_scenes.h"

namespace twopass {
namespace {

// The smooth irradiance (luminance) at world point p of a surface facing `normal`, found
// by a ray down the normal; the hit's patch is returned so callers can tell surfaces apart.
struct SurfaceSample {
  bool hit = false;
  uint32_t patch = kNoIndex;
  ElementId leaf;
  float value = 0;
};

SurfaceSample smoothAt(const RenderScene& scene, const Pass1Solution& s, Vec3 p, Vec3 normal) {
  const float lift = 1e-3f;
  const Ray ray{p + normal * lift, normal * -1.0f, 2 * lift};
  const std::optional<Hit> hit = scene.intersect(ray);
  SurfaceSample out;
  if (!hit || std::fabs(hit->t - lift) > 1e-5f) return out;
  out.hit = true;
  out.patch = s.hierarchy.patchOfTriangle(hit->triangle);
  out.leaf = s.leafAt(hit->triangle, hit->b1, hit->b2, true);
  out.value = luminance(s.smoothIrradiance(hit->triangle, hit->b1, hit->b2, true));
  return out;
}

struct Continuity {
  double worst = 0;           // largest |inside - outside| / local scale
  size_t pairs = 0;           // point pairs compared
  size_t crossPatchPairs = 0;  // of which the two points lie on different patches
  size_t sizeChangePairs = 0;   // of which the two leaves differ in size
  std::string worstPlace;
};

// For every front-side diffuse leaf, points along each edge (including its midpoint,
// where a finer neighbour's T-vertex sits), a small step inside and outside the leaf,
// compared when both land on the same material in the same plane (to 3 degrees). The
// error is relative to the largest corner value of the two leaves (the interpolants' own
// range); the hit points' float rounding (~1e-7 of the triangle) costs ~1e-4 of it at the
// smallest leaves of a large triangle.
Continuity measureContinuity(const RenderScene& scene, const Pass1Solution& s) {
  const auto& elements = s.hierarchy.elements();
  const auto& patches = s.hierarchy.patches();
  const CornerValues& table = s.cornerValues();
  double globalMax = 0;
  for (const Rgb& c : table.irradiance) globalMax = std::max(globalMax, double(luminance(c)));
  Continuity result;
  for (uint32_t e = 0; e < elements.size(); ++e) {
    const SurfaceElement& leaf = elements[e];
    const Patch& patch = patches[leaf.patch];
    if (!leaf.isLeaf() || leaf.backSide || !patch.diffuse) continue;
    Vec3 corners[4];
    const int count = s.hierarchy.elementCorners(e, corners);
    auto largestCorner = [&](uint32_t leafIndex) {
      double largest = 0;
      for (int k = 0; k < (patches[elements[leafIndex].patch].isQuad ? 4 : 3); ++k)
        largest = std::max(largest, double(luminance(table.irradiance[table.offset[leafIndex] + uint32_t(k)])));
      return largest;
    };
    const Vec3 centroid = s.hierarchy.elementCentroid(e);
    for (int k = 0; k < count; ++k) {
      const Vec3 a = corners[k], b = corners[(k + 1) % count];
      const Vec3 along = normalize(b - a);
      for (float t : {0.1f, 0.25f, 0.4f, 0.5f, 0.6f, 0.75f, 0.9f}) {
        const Vec3 p = a + (b - a) * t;
        Vec3 inward = centroid - p;
        inward = normalize(inward - along * dot(inward, along));
        // Two steps, to extrapolate the gradient away: both interpolants are linear across
        // the edge, so the jump at the edge is 2 d(step) - d(2 step) to rounding.
        const float step = 1e-3f * length(b - a);
        const SurfaceSample in1 = smoothAt(scene, s, p + inward * step, patch.normal);
        const SurfaceSample out1 = smoothAt(scene, s, p - inward * step, patch.normal);
        const SurfaceSample in2 = smoothAt(scene, s, p + inward * (2 * step), patch.normal);
        const SurfaceSample out2 = smoothAt(scene, s, p - inward * (2 * step), patch.normal);
        if (!in1.hit || !out1.hit || !in2.hit || !out2.hit || in1.patch != leaf.patch) continue;
        if (in1.leaf != in2.leaf || out1.leaf != out2.leaf || in1.leaf.index() != e) continue;
        const Patch& other = patches[out1.patch];
        if (!other.diffuse || other.material != patch.material || dot(other.normal, patch.normal) < 0.9986f) continue;
        ++result.pairs;
        result.crossPatchPairs += out1.patch != leaf.patch;
        result.sizeChangePairs += out1.leaf.valid() && elements[out1.leaf.index()].area != leaf.area;
        const double jump = 2.0 * (double(in1.value) - double(out1.value)) - (double(in2.value) - double(out2.value));
        const double scale = std::max({1e-3 * globalMax, largestCorner(e), largestCorner(out1.leaf.index())});
        const double error = std::fabs(jump) / scale;
        if (error > result.worst) {
          result.worst = error;
          char place[400];
          const uint32_t o = out1.leaf.index();
          std::snprintf(place, sizeof place,
                        "leaf %u (patch %u, level %d) edge %d t %.2f: %g vs %g (leaf %u, patch %u, level %d)", e,
                        leaf.patch, int(leaf.level), k, double(t), double(in1.value), double(out1.value), o,
                        out1.patch, int(elements[o].level));
          result.worstPlace = place;
        }
      }
    }
  }
  return result;
}

// Largest relative gap, over the diffuse patches, between the patch mean of the smooth
// irradiance (stratified over its triangles) and the flat mean (area-weighted leaf values),
// for patches whose flat mean exceeds `floor` times the largest.
double worstMeanError(const RenderScene& scene, const Pass1Solution& s, double floorFraction) {
  const auto& elements = s.hierarchy.elements();
  const auto& patches = s.hierarchy.patches();
  std::vector<double> flat(patches.size(), 0.0);
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && !elements[e].backSide && patches[elements[e].patch].diffuse)
      flat[elements[e].patch] += double(elements[e].area) * luminance(s.irradiance[e]);
  double largest = 0;
  for (uint32_t p = 0; p < patches.size(); ++p) {
    flat[p] /= patches[p].area;
    largest = std::max(largest, flat[p]);
  }
  double worst = 0;
  constexpr int kGrid = 48;  // kGrid^2 equal sub-triangles per triangle, sampled at centroids
  for (uint32_t p = 0; p < patches.size(); ++p) {
    if (!patches[p].diffuse || !(flat[p] > floorFraction * largest)) continue;
    double sum = 0, area = 0;
    for (uint32_t triangle : patches[p].triangles) {
      if (triangle == kNoIndex) continue;
      const double triangleArea = scene.triangleArea(triangle);
      double triangleSum = 0;
      for (int i = 0; i < kGrid; ++i)
        for (int j = 0; i + j < kGrid; ++j) {
          triangleSum += luminance(s.smoothIrradiance(triangle, (i + 1 / 3.0f) / kGrid, (j + 1 / 3.0f) / kGrid, true));
          if (i + j + 1 < kGrid)
            triangleSum +=
                luminance(s.smoothIrradiance(triangle, (i + 2 / 3.0f) / kGrid, (j + 2 / 3.0f) / kGrid, true));
        }
      sum += triangleSum / (kGrid * kGrid) * triangleArea;
      area += triangleArea;
    }
    worst = std::max(worst, std::fabs(sum / area - flat[p]) / flat[p]);
  }
  return worst;
}

// A floor of two patch kinds sharing edges: a 4 x 4 grid of triangles with jittered inner
// vertices (every triangle its own patch) on x in [0, 1], and quad patches on x in [1, 3]
// meeting the grid and each other at T-junctions. Leaves are refined at random to five levels and given random values, far
// rougher than any solve: only the corner construction keeps the field continuous.
Pass1Solution handMadeSolution(const RenderScene& scene) {
  Pass1Solution s;
  s.hierarchy.build(scene, false);
  RandomStream rng(21, 0, 0);
  for (uint32_t e = 0; e < s.hierarchy.elements().size(); ++e) {
    const SurfaceElement& element = s.hierarchy.elements()[e];
    if (element.isLeaf() && element.level < 5 && rng.next1D() < (element.level == 0 ? 0.9f : 0.45f))
      s.hierarchy.subdivide(e);
  }
  const size_t n = s.hierarchy.elements().size();
  s.radiosity.assign(n, Rgb(0.0f));
  s.irradiance.assign(n, Rgb(0.0f));
  for (uint32_t e = 0; e < n; ++e) {
    const Vec2 u = rng.next2D();
    s.irradiance[e] = Rgb(0.2f + 3.0f * u.x, 0.2f + 3.0f * u.y, 1.0f);
    s.radiosity[e] = s.irradiance[e] * 0.7f;
  }
  s.prepareQueries();
  s.buildCornerValues();
  return s;
}

SceneDescription jitteredFloorBesideSlabs() {
  SceneDescription d;
  const uint32_t white = addMaterial(d, pass1test::diffuse(Rgb(0.7f)));
  constexpr int kCells = 4;
  const auto grid = pass1test::jitteredFloorGrid();
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      addTriangle(d, grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], white, "floor");
      addTriangle(d, grid[i][j], grid[i + 1][j + 1], grid[i + 1][j], white, "floor");
    }
  // Beside it two slabs split at z = 0.3, and beyond them one whole slab: mesh T-junctions
  // at ratios no subdivision reaches (0.3 on the long edge, 0.25 / 0.3 on the short ones).
  addQuad(d, {1, 0, 0}, {1, 0, 0.3f}, {2, 0, 0.3f}, {2, 0, 0}, white, "slab");
  addQuad(d, {1, 0, 0.3f}, {1, 0, 1}, {2, 0, 1}, {2, 0, 0.3f}, white, "slab");
  addQuad(d, {2, 0, 0}, {2, 0, 1}, {3, 0, 1}, {3, 0, 0}, white, "slab");
  return d;
}

TEST(Pass1SmoothShading, HandMadeHierarchyIsContinuousAcrossEveryLeafAndPatchEdge) {
  RenderScene scene(jitteredFloorBesideSlabs());
  const Pass1Solution s = handMadeSolution(scene);
  const Continuity c = measureContinuity(scene, s);
  std::printf("hand-made: %zu pairs (%zu across patches, %zu between leaves of different sizes), worst %.3g at %s\n", c.pairs,
              c.crossPatchPairs, c.sizeChangePairs, c.worst, c.worstPlace.c_str());
  EXPECT_GT(c.pairs, 5000u);
  EXPECT_GT(c.crossPatchPairs, 500u);
  EXPECT_GT(c.sizeChangePairs, 1000u);
  // Measured 9e-5; the corner table of bfbb53b (dyadic T-junctions only) gave 0.385.
  EXPECT_LT(c.worst, 5e-4) << c.worstPlace;
}

TEST(Pass1SmoothShading, SolvedCornellBoxIsContinuousAndKeepsPatchMeans) {
  RenderScene scene(pass1test::cornellBox(true));
  Pass1Settings settings;
  settings.particles = 300'000;
  Pass1Solution s = solvePass1(scene, settings);
  s.buildCornerValues();
  const Continuity c = measureContinuity(scene, s);
  std::printf("cornell: %zu pairs (%zu across patches, %zu between leaves of different sizes), worst %.3g at %s\n", c.pairs,
              c.crossPatchPairs, c.sizeChangePairs, c.worst, c.worstPlace.c_str());
  EXPECT_GT(c.pairs, 10000u);
  EXPECT_GT(c.sizeChangePairs, 1000u);
  // Measured 8e-5; bfbb53b gave 0.13, where the ceiling pieces meet at z = 332 mm.
  EXPECT_LT(c.worst, 5e-4) << c.worstPlace;
  // Gouraud interpolation of area-weighted corner averages keeps patch means only roughly:
  // measured 2.9% at worst (patches above 1% of the brightest), bfbb53b 3.3%.
  const double meanError = worstMeanError(scene, s, 0.01);
  std::printf("cornell: worst patch mean error %.3g\n", meanError);
  EXPECT_LT(meanError, 0.05);
}

// Per channel, the area integral of the interpolated values (each leaf's interpolation
// averages its corners) over that of the flat leaf values, for radiosity and irradiance,
// worst over the channels of both sides.
double worstEnergyRatioError(const Pass1Solution& s) {
  const auto& elements = s.hierarchy.elements();
  const CornerValues& corners = s.cornerValues();
  double flat[2][2][3] = {}, smooth[2][2][3] = {};  // [side][radiosity, irradiance][channel]
  for (uint32_t e = 0; e < elements.size(); ++e) {
    if (corners.offset[e] == kNoIndex) continue;
    const int n = s.hierarchy.patches()[elements[e].patch].isQuad ? 4 : 3;
    const int side = elements[e].backSide ? 1 : 0;
    const Rgb values[2] = {s.reflectedRadiosityOf(ElementId::make(ElementKind::Surface, e)), s.irradiance[e]};
    for (int k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) {
        smooth[side][0][c] += double(corners.radiosity[corners.offset[e] + uint32_t(k)][c]) * elements[e].area / n;
        smooth[side][1][c] += double(corners.irradiance[corners.offset[e] + uint32_t(k)][c]) * elements[e].area / n;
      }
    for (int q = 0; q < 2; ++q)
      for (int c = 0; c < 3; ++c) flat[side][q][c] += double(values[q][c]) * elements[e].area;
  }
  double worst = 0;
  for (int side = 0; side < 2; ++side)
    for (int q = 0; q < 2; ++q)
      for (int c = 0; c < 3; ++c)
        if (flat[side][q][c] > 0) worst = std::max(worst, std::fabs(smooth[side][q][c] / flat[side][q][c] - 1.0));
  return worst;
}

// Corner averaging alone shifts a surface's energy (measured without the scaling: the rough
// hand-made field by 5.8%, the solved Cornell box by 0.97%, worst channel of a side): every
// surface's corners are scaled to give it back.
TEST(Pass1SmoothShading, InterpolationKeepsEachSurfacesEnergy) {
  RenderScene floor(jitteredFloorBesideSlabs());
  const double handMade = worstEnergyRatioError(handMadeSolution(floor));
  RenderScene box(pass1test::cornellBox(true));
  Pass1Settings settings;
  settings.particles = 100'000;
  Pass1Solution s = solvePass1(box, settings);
  s.buildCornerValues();
  const double cornell = worstEnergyRatioError(s);
  std::printf("energy of the interpolation against the flat values: hand-made %.3g, cornell %.3g\n", handMade, cornell);
  EXPECT_LT(handMade, 1e-4);
  EXPECT_LT(cornell, 1e-4);
}

// Surfaces are processed in parallel, each on its own: the table has the same bits on one
// thread as on all of them.
TEST(Pass1SmoothShading, CornerTableDoesNotDependOnTheThreadCount) {
  RenderScene scene(pass1test::cornellBox(true));  // some twenty surfaces
  Pass1Settings settings;
  settings.particles = 100'000;
  Pass1Solution s = solvePass1(scene, settings);
  s.buildCornerValues();
  CornerValues single;
  tbb::task_arena oneThread(1);
  oneThread.execute([&] { single = s.computeCornerValues(); });
  const CornerValues& all = s.cornerValues();
  ASSERT_EQ(single.offset, all.offset);
  ASSERT_EQ(single.irradiance.size(), all.irradiance.size());
  for (size_t i = 0; i < all.irradiance.size(); ++i) {
    ASSERT_EQ(single.irradiance[i], all.irradiance[i]) << i;
    ASSERT_EQ(single.radiosity[i], all.radiosity[i]) << i;
  }
}

}  // namespace
}  // namespace twopass
