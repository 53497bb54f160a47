// Shadows on finely tessellated surfaces: clusters are blind to visibility, so direct light
// must land on patches (or below), never on a cluster spanning lit and shadowed patches.
#include <gtest/gtest.h>

#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"

namespace twopass {
namespace {

TEST(Pass1Shadows, UmbraPatchesOfATessellatedFloorGetNoLight) {
  // Floor [0,1]^2 at y = 0 as 16 x 16 quad patches, lamp [0.45,0.55]^2 at y = 1 facing down,
  // a black square [0.4,0.6]^2 at y = 0.5 between them. A floor point x is hidden from lamp
  // point x_l when (x + x_l) / 2 is in [0.4, 0.6]: the umbra is [0.35, 0.65]^2. Nothing else
  // reflects (black occluder, black lamp), so umbra patches receive no direct light; the
  // only thing that can reach them is a cluster's uniform spread of the (indirect) light
  // the floor sends to the occluder's underside, when they share a cluster with it.
  SceneDescription d;
  const uint32_t white = addMaterial(d, pass1test::diffuse(Rgb(0.8f)));
  const uint32_t black = addMaterial(d, pass1test::diffuse(Rgb(0.0f)));
  const uint32_t lamp = addMaterial(d, pass1test::diffuse(Rgb(0.0f), Rgb(30.0f)));
  constexpr int kCells = 16;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      const float x0 = float(i) / kCells, x1 = float(i + 1) / kCells, z0 = float(j) / kCells, z1 = float(j + 1) / kCells;
      addQuad(d, {x0, 0, z0}, {x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, white, "floor");  // faces +y
    }
  addQuad(d, {0.4f, 0.5f, 0.4f}, {0.6f, 0.5f, 0.4f}, {0.6f, 0.5f, 0.6f}, {0.4f, 0.5f, 0.6f}, black, "occluder");
  addQuad(d, {0.45f, 1, 0.45f}, {0.55f, 1, 0.45f}, {0.55f, 1, 0.55f}, {0.45f, 1, 0.55f}, lamp, "lamp");  // faces -y
  RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 400'000;
  // A coarse oracle, as on a large scene where one patch's transfer is a tiny share of the
  // emitted power: on its own it would let clusters of floor patches receive.
  settings.eps = 0.05f;
  const Pass1Solution s = solvePass1(scene, settings);
  double umbra = 0, lit = 0;
  double umbraArea = 0;
  int litPatches = 0;
  for (uint32_t p = 0; p < s.hierarchy.patches().size(); ++p) {
    const Patch& patch = s.hierarchy.patches()[p];
    if (patch.material != white) continue;
    // Patch bounds (the pairing of triangles into parallelograms may cross the quads).
    Bounds3 b;
    b.extend(patch.origin);
    b.extend(patch.origin + patch.edge1);
    b.extend(patch.origin + patch.edge2);
    if (patch.isQuad) b.extend(patch.origin + patch.edge1 + patch.edge2);
    const float x0 = b.lower.x, x1 = b.upper.x, z0 = b.lower.z, z1 = b.upper.z;
    const double h = sumComponents(s.irradiance[p]);
    if (x0 >= 0.35f && x1 <= 0.65f && z0 >= 0.35f && z1 <= 0.65f) {
      umbra = std::max(umbra, h);
      umbraArea += patch.area;
    } else if (x1 <= 0.25f || x0 >= 0.75f || z1 <= 0.25f || z0 >= 0.75f) {  // fully lit
      lit += h;
      ++litPatches;
    }
  }
  ASSERT_GT(umbraArea, 0.5 * 0.25 * 0.25);  // most of the 4 x 4 cells inside [0.35, 0.65]^2
  ASSERT_GT(litPatches, 0);
  EXPECT_GT(lit / litPatches, 0.0);
  // Direct light landing on clusters gave the umbra 67% of the lit irradiance; patches or
  // below: 0.55% (the indirect spread above; 0 without clusters).
  EXPECT_LT(umbra, 0.02 * lit / litPatches) << "mean lit irradiance " << lit / litPatches;
}

}  // namespace
}  // namespace twopass
