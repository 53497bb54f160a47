// The Cornell box (REFERENCES.md, in metres): where the oracle refines, and agreement of
// each wall's pass-1 radiosity with the reference path tracer's radiance x pi.
#include <gtest/gtest.h>

#include <array>

#include "path_tracer/path_integrator.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"
#include "scene/camera_rays.h"

namespace twopass {
namespace {

// How much of the lamp a point sees: the fraction of a 6 x 6 grid of lamp points (cell
// centres) whose segment to the point is unblocked. 0: umbra, 1: fully lit, else penumbra.
double lampVisibility(const RenderScene& scene, Vec3 point, Vec3 normal) {
  const float x0 = 0.213f, x1 = 0.343f, z0 = 0.227f, z1 = 0.332f, y = 0.5488f;
  constexpr int kGrid = 6;
  int visible = 0;
  const Vec3 origin = point + normal * 1e-4f;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j) {
      const Vec3 lamp{x0 + (x1 - x0) * (float(i) + 0.5f) / kGrid, y, z0 + (z1 - z0) * (float(j) + 0.5f) / kGrid};
      visible += scene.occluded(Ray{origin, lamp - origin, 0.999f}) ? 0 : 1;
    }
  return double(visible) / double(kGrid * kGrid);
}

// The demand: refinement follows the blocks' shadow boundaries. Compared: floor
// leaves inside a penumbra (computed from the lamp and the blocks by the shadow rays above,
// at the leaf's centroid) against back-wall leaves of the wall's middle that are fully lit
// at every corner and the centroid (so outside the tall block's penumbra on that wall).
TEST(Pass1Refinement, FinerAlongTheBlockShadowThanInTheMiddleOfTheBackWall) {
  RenderScene scene(pass1test::cornellBox(true));
  Pass1Settings settings;
  settings.particles = 2'000'000;
  const Pass1Solution s = solvePass1(scene, settings);
  const auto& d = scene.description();
  const uint32_t floorPatch = s.hierarchy.patchOfTriangle(d.objects[pass1test::objectNamed(d, "floor")].firstTriangle);
  const uint32_t backPatch = s.hierarchy.patchOfTriangle(d.objects[pass1test::objectNamed(d, "back")].firstTriangle);
  double penumbraArea = 0, litArea = 0;
  size_t penumbraLeaves = 0, litLeaves = 0, penumbraLeavesAtMinimum = 0;
  const double minArea = settings.minAreaFraction * s.hierarchy.totalDiffuseArea();
  const auto& elements = s.hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e) {
    if (!elements[e].isLeaf() || elements[e].backSide) continue;
    const Vec3 c = s.hierarchy.elementCentroid(e);
    const Vec3 n = s.hierarchy.elementNormal(e);
    if (elements[e].patch == floorPatch) {
      const double v = lampVisibility(scene, c, n);
      if (v > 0 && v < 1) {
        ++penumbraLeaves;
        penumbraArea += elements[e].area;
        penumbraLeavesAtMinimum += elements[e].area < 4 * minArea;
      }
    } else if (elements[e].patch == backPatch && std::fabs(c.x - 0.278) < 0.15 && std::fabs(c.y - 0.274) < 0.15) {
      Vec3 corners[4];
      const int count = s.hierarchy.elementCorners(e, corners);
      bool lit = lampVisibility(scene, c, n) == 1.0;
      for (int k = 0; k < count && lit; ++k) lit = lampVisibility(scene, c + (corners[k] - c) * 0.999f, n) == 1.0;
      if (lit) {
        ++litLeaves;
        litArea += elements[e].area;
      }
    }
  }
  ASSERT_GT(penumbraLeaves, 0u);
  ASSERT_GT(litLeaves, 0u);
  const double penumbraDensity = double(penumbraLeaves) / penumbraArea, litDensity = double(litLeaves) / litArea;
  // Before the penumbra criterion went down to the minimum area: 9 times; now 16 times.
  EXPECT_GT(penumbraDensity, 10.0 * litDensity)
      << penumbraLeaves << " penumbra leaves (" << penumbraArea << " m^2), " << litLeaves << " lit leaves ("
      << litArea << " m^2), densities " << penumbraDensity << " " << litDensity << " per m^2";
  // Most penumbra leaves are as small as allowed (the rest straddle no shadow edge of the
  // points that happened to shoot at them).
  EXPECT_GT(double(penumbraLeavesAtMinimum), 0.5 * double(penumbraLeaves)) << penumbraLeavesAtMinimum;
}

TEST(Pass1Refinement, ClosedUniformBoxWithCoarseOracleStaysUnrefined) {
  // eps so large that every patch already passes: A pi rho E_est <= 1 * pi * 0.5 * 1 < eps Phi.
  SceneDescription d;
  addMaterial(d, pass1test::diffuse(Rgb(0.5f), Rgb(kInvPi)));
  addBox(d, {0, 0, 0}, {1, 1, 1}, 0, true, "room");
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 200'000;
  settings.eps = 0.6f;  // eps Phi_max = 3.6 > pi * 0.5 * max B (2) = 3.14
  const Pass1Solution s = solvePass1(scene, settings);
  size_t interior = 0;
  for (const SurfaceElement& e : s.hierarchy.elements()) interior += !e.isLeaf();
  EXPECT_EQ(interior, 0u);
}

TEST(Pass1Cornell, WallRadiosityMatchesThePathTracer) {
  RenderScene scene(pass1test::cornellBox(true));
  Pass1Settings settings;
  settings.particles = 3'000'000;
  const Pass1Solution s = solvePass1(scene, settings);

  Camera camera;
  camera.position = {0.278f, 0.273f, -0.8f};
  camera.forward = {0, 0, 1};
  camera.up = {0, 1, 0};
  camera.yfov = 2.0f * std::atan(12.5f / 35.0f);
  PathTracerSettings pt;
  pt.width = pt.height = 64;
  pt.samplesPerPixel = 256;
  pt.maxDepth = 64;
  CancelToken cancel;
  const PathRenderResult reference = renderPathTraced(scene, camera, pt, cancel, {});
  const ImageLayer* beauty = reference.image.findLayer("");
  ASSERT_NE(beauty, nullptr);

  // Per wall (objects 0..4), the same pixels in both: pixels whose centre ray and four
  // offset rays hit the same object (no edges), pass-1 B at the centre-ray hit.
  const PinholeCamera pinhole(camera, pt.width, pt.height);
  const auto& d = scene.description();
  const char* names[5] = {"floor", "ceiling", "back", "right", "left"};
  auto objectOf = [&](uint32_t triangle) {
    for (size_t o = 0; o < d.objects.size(); ++o)
      if (triangle >= d.objects[o].firstTriangle && triangle < d.objects[o].firstTriangle + d.objects[o].triangleCount)
        for (int w = 0; w < 5; ++w)
          if (d.objects[o].name == names[w]) return w;
    return -1;
  };
  std::array<double, 5> pathSum{}, pass1Sum{};
  std::array<int, 5> pixels{};
  for (int y = 0; y < pt.height; ++y)
    for (int x = 0; x < pt.width; ++x) {
      const Ray ray = pinhole.generateRay(x + 0.5f, y + 0.5f);
      const std::optional<Hit> hit = scene.intersect(ray);
      if (!hit) continue;
      const int object = objectOf(hit->triangle);
      if (object < 0 || object > 4) continue;
      bool interior = true;
      for (auto [dx, dy] : {std::pair{0.0f, 0.0f}, {0.999f, 0.0f}, {0.0f, 0.999f}, {0.999f, 0.999f}}) {
        const std::optional<Hit> h = scene.intersect(pinhole.generateRay(x + dx, y + dy));
        interior &= h && objectOf(h->triangle) == object;
      }
      if (!interior) continue;
      const float* p = &beauty->pixels[(size_t(y) * pt.width + x) * 4];
      pathSum[object] += kPi * luminance(Rgb(p[0], p[1], p[2]));
      pass1Sum[object] += luminance(s.radiosityOf(s.leafAt(hit->triangle, hit->b1, hit->b2, true)));
      ++pixels[object];
    }
  for (int o = 0; o < 5; ++o) {
    ASSERT_GT(pixels[o], 50) << names[o];
    EXPECT_NEAR(pass1Sum[o] / pathSum[o], 1.0, 0.03) << names[o] << " ratio " << pass1Sum[o] / pathSum[o] << ": pass 1 " << pass1Sum[o] / pixels[o]
                                                     << ", path tracer " << pathSum[o] / pixels[o];
  }
}

}  // namespace
}  // namespace twopass
