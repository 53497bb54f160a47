// Pass 1's smooth (corner-interpolated) values: no cracks at T-junctions nor across patch
// edges, where the flat element values jump.
#include <gtest/gtest.h>

#include <set>

#include "core/rng.h"
#include "pass1_hmcr/pass1_solver.h"
#include "../pass1/pass1_test_scenes.h"

namespace twopass {
namespace {

TEST(Pass1SmoothCorners, SmoothShadingHasNoCracksAtTJunctions) {
  RenderScene scene(pass1test::cornellBox(true));
  Pass1Settings settings;
  settings.particles = 400'000;
  Pass1Solution s = solvePass1(scene, settings);
  s.buildCornerValues();
  const auto& d = scene.description();
  const uint32_t floorTriangle = d.objects[pass1test::objectNamed(d, "floor")].firstTriangle;
  // Pairs of points 1e-6 apart (in barycentrics, ~0.5 um) all over a floor triangle, which
  // holds leaves of many sizes: the smooth value may change only by its gradient times the
  // step, the flat value jumps at every leaf edge it crosses. (At 1e-5 the true gradient
  // across the blocks' contact penumbrae, refined to ~2 mm leaves, reaches 2e-3 largest.)
  double smoothJump = 0, flatJump = 0, largest = 0;
  RandomStream rng(5, 0, 0);
  for (int i = 0; i < 40000; ++i) {
    Vec2 b = rng.next2D();
    if (b.x + b.y > 0.98f) b = {0.98f - b.x * 0.98f, 0.98f - b.y * 0.98f};
    const float step = 1e-6f;
    const Rgb a = s.smoothIrradiance(floorTriangle, b.x, b.y, true);
    const Rgb c = s.smoothIrradiance(floorTriangle, b.x + step, b.y, true);
    smoothJump = std::max(smoothJump, double(std::fabs(luminance(a) - luminance(c))));
    const Rgb fa = s.irradianceOf(s.leafAt(floorTriangle, b.x, b.y, true));
    const Rgb fc = s.irradianceOf(s.leafAt(floorTriangle, b.x + step, b.y, true));
    flatJump = std::max(flatJump, double(std::fabs(luminance(fa) - luminance(fc))));
    largest = std::max(largest, double(luminance(a)));
  }
  ASSERT_GT(largest, 0.0);
  EXPECT_GT(flatJump, 0.02 * largest);     // the test does cross element edges
  EXPECT_LT(smoothJump, 1e-3 * largest);   // and the smooth value does not jump there
}

// A floor made of 32 irregular triangles (each its own patch) lit by a small lamp: the
// smooth value on the two sides of every interior mesh edge agrees (corners shared across
// patches, hanging corners along the edge following the coarser side), while the flat
// value jumps there.
TEST(Pass1SmoothCorners, SmoothShadingIsContinuousAcrossPatchEdgesOfAFlatWall) {
  SceneDescription d;
  const uint32_t white = addMaterial(d, pass1test::diffuse(Rgb(0.7f)));
  const uint32_t lamp = addMaterial(d, pass1test::diffuse(Rgb(0.0f), Rgb(20.0f)));
  constexpr int kCells = 4;
  const auto grid = pass1test::jitteredFloorGrid();
  struct Edge {
    Vec3 a, b;
  };
  std::vector<Edge> interiorEdges;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      // Front faces +y: (x, z) -> (x, z + 1) -> (x + 1, z) is counter-clockwise seen from above.
      addTriangle(d, grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], white, "floor");
      addTriangle(d, grid[i][j], grid[i + 1][j + 1], grid[i + 1][j], white, "floor");
      interiorEdges.push_back({grid[i][j], grid[i + 1][j + 1]});  // the diagonal
      if (i + 1 < kCells) interiorEdges.push_back({grid[i + 1][j], grid[i + 1][j + 1]});
      if (j + 1 < kCells) interiorEdges.push_back({grid[i][j + 1], grid[i + 1][j + 1]});
    }
  addQuad(d, {0.25f, 0.6f, 0.25f}, {0.35f, 0.6f, 0.25f}, {0.35f, 0.6f, 0.35f}, {0.25f, 0.6f, 0.35f}, lamp, "lamp");
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 300'000;
  Pass1Solution s = solvePass1(scene, settings);
  s.buildCornerValues();
  auto onFloor = [&](float x, float z, bool smooth) {
    const Ray ray{{x, 0.3f, z}, {0, -1, 0}};
    const std::optional<Hit> hit = scene.intersect(ray);
    EXPECT_TRUE(hit.has_value());
    if (!hit) return 0.0f;
    if (smooth) return luminance(s.smoothIrradiance(hit->triangle, hit->b1, hit->b2, true));
    return luminance(s.irradianceOf(s.leafAt(hit->triangle, hit->b1, hit->b2, true)));
  };
  double smoothJump = 0, flatJump = 0, largest = 0;
  for (const Edge& edge : interiorEdges)
    for (float t : {0.1f, 0.27f, 0.5f, 0.63f, 0.9f}) {
      const Vec3 p = edge.a + (edge.b - edge.a) * t;
      const Vec3 along = normalize(edge.b - edge.a);
      const Vec3 across = Vec3(-along.z, 0.0f, along.x) * 1e-5f;
      const float a = onFloor(p.x + across.x, p.z + across.z, true), b = onFloor(p.x - across.x, p.z - across.z, true);
      smoothJump = std::max(smoothJump, double(std::fabs(a - b)));
      largest = std::max(largest, double(std::max(a, b)));
      flatJump = std::max(flatJump, double(std::fabs(onFloor(p.x + across.x, p.z + across.z, false) -
                                                     onFloor(p.x - across.x, p.z - across.z, false))));
    }
  ASSERT_GT(largest, 0.0);
  EXPECT_GT(flatJump, 0.02 * largest);  // the leaves on the two sides do differ
  // 2e-5 apart: the gradient (at most ~20 largest / m near the lamp) allows 4e-4 largest.
  EXPECT_LT(smoothJump, 1e-3 * largest) << "flat jump " << flatJump << ", largest " << largest;
}

}  // namespace
}  // namespace twopass
