// Energy tests with closed-form answers: the white furnace (with and without glass and
// mirrors inside) and mirror reflectance.
#include <gtest/gtest.h>

#include "path_tracer/path_integrator.h"
#include "scene/render_scene.h"
#include "test_scenes.h"

namespace twopass {
namespace {

using test::diffuse;
using test::furnaceBox;
using test::lookAt;
using test::meanChannel;

PathRenderResult render(const SceneDescription& description, const Camera& camera, int size, int spp, int maxDepth,
                        uint64_t seed = 1) {
  const RenderScene scene{SceneDescription(description)};
  PathTracerSettings settings;
  settings.width = settings.height = size;
  settings.samplesPerPixel = spp;
  settings.maxDepth = maxDepth;
  settings.seed = seed;
  return renderPathTraced(scene, camera, settings, CancelToken{}, nullptr);
}

const Camera kInsideCamera = lookAt({0.5f, 0.45f, 0.1f}, {0.1f, 0.05f, 1}, {0, 1, 0}, 1.2f);

// Every surface emits E and reflects rho: the radiance everywhere is E / (1 - rho).
// 16 x 16 pixels, 64 samples each (16384 paths); max depth 1000 (rho^1000 is nothing),
// Russian roulette keeps the paths short on average.
class Furnace : public ::testing::TestWithParam<float> {};

TEST_P(Furnace, PixelMeanIsEmissionOverOneMinusAlbedo) {
  const float rho = GetParam();
  const float emission = 0.5f;
  const PathRenderResult result = render(furnaceBox(rho, emission), kInsideCamera, 16, 64, 1000);
  const double expected = emission / (1.0 - rho);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(meanChannel(result.image, c), expected, 0.01 * expected) << "channel " << c;
  EXPECT_EQ(result.samplesPerPixel, 64);
  EXPECT_FALSE(result.interrupted);
  EXPECT_EQ(result.nonFiniteSamples, 0u);
}

INSTANTIATE_TEST_SUITE_P(Albedo, Furnace, ::testing::Values(0.5f, 0.8f));

TEST(Furnace, TruncatedDepthGivesTheGeometricSeries) {
  // With at most d bounces the furnace value is E (1 + rho + ... + rho^d): a check that
  // NEE and the MIS-weighted emission hits are neither lost nor double counted per bounce.
  const float rho = 0.5f, emission = 1.0f;
  for (int depth : {0, 1, 2}) {
    const PathRenderResult result = render(furnaceBox(rho, emission), kInsideCamera, 16, 32, depth);
    double expected = 0, term = emission;
    for (int k = 0; k <= depth; ++k, term *= rho) expected += term;
    EXPECT_NEAR(meanChannel(result.image, 0), expected, 0.01 * expected) << "max depth " << depth;
  }
}

// The same furnace 10 km from the origin, where positions round to ~1 mm: without
// scale-aware ray offsets continuation rays would re-hit their own surface and lose energy.
TEST(Furnace, FarFromTheOriginKeepsTheFurnaceValue) {
  const float rho = 0.8f, emission = 0.5f;
  const Vec3 offset{1.0e4f, -1.0e4f, 1.0e4f};
  SceneDescription scene;
  addBox(scene, offset, offset + Vec3(1.0f), addMaterial(scene, diffuse(Rgb(rho), Rgb(emission))), true, "far");
  const Camera camera = lookAt(offset + Vec3(0.5f, 0.45f, 0.1f), {0.1f, 0.05f, 1}, {0, 1, 0}, 1.2f);
  const PathRenderResult result = render(scene, camera, 16, 64, 1000);
  const double expected = emission / (1.0 - rho);
  EXPECT_NEAR(meanChannel(result.image, 0), expected, 0.01 * expected);
  EXPECT_EQ(result.nonFiniteSamples, 0u);
}

// A lossless glass sphere in the furnace changes nothing: radiance is E / (1 - rho)
// through it (the eta^2 compression inside cancels on the way out).
TEST(Furnace, GlassSphereKeepsTheFurnaceValue) {
  const float rho = 0.5f, emission = 0.5f;
  SceneDescription scene = furnaceBox(rho, emission);
  Material glass;
  glass.kind = MaterialKind::Dielectric;
  glass.baseColor = Rgb(1.0f);
  glass.ior = 1.5f;
  test::addIcosphere(scene, {0.5f, 0.5f, 0.5f}, 0.3f, 3, addMaterial(scene, glass));
  // The camera looks straight at the sphere, which fills most of the view.
  const Camera camera = lookAt({0.5f, 0.5f, 0.05f}, {0, 0, 1}, {0, 1, 0}, 0.9f);
  const PathRenderResult result = render(scene, camera, 16, 64, 1000);
  const double expected = emission / (1.0 - rho);
  EXPECT_NEAR(meanChannel(result.image, 1), expected, 0.01 * expected);
}

// Seen from inside glass of index n the equilibrium radiance is n^2 times the outside one
// (the radiance scaling of refraction for camera paths).
TEST(Furnace, InsideGlassTheRadianceIsScaledByEtaSquared) {
  const float rho = 0.5f, emission = 0.5f, ior = 1.5f;
  SceneDescription scene = furnaceBox(rho, emission);
  Material glass;
  glass.kind = MaterialKind::Dielectric;
  glass.ior = ior;
  glass.baseColor = Rgb(1.0f);
  test::addIcosphere(scene, {0.5f, 0.5f, 0.5f}, 0.4f, 3, addMaterial(scene, glass));
  const Camera camera = lookAt({0.5f, 0.5f, 0.5f}, {0.2f, 0.1f, 1}, {0, 1, 0}, 1.0f);
  const PathRenderResult result = render(scene, camera, 32, 64, 1000);
  const double expected = ior * ior * emission / (1.0 - rho);
  EXPECT_NEAR(meanChannel(result.image, 2), expected, 0.01 * expected);
  EXPECT_EQ(result.nonFiniteSamples, 0u);
}

// Same with a glass slab (a box) in front of the camera and a perfect mirror on one wall.
TEST(Furnace, GlassSlabAndPerfectMirrorKeepTheFurnaceValue) {
  const float rho = 0.8f, emission = 0.2f;
  SceneDescription scene = furnaceBox(rho, emission);
  Material glass;
  glass.kind = MaterialKind::Dielectric;
  glass.ior = 1.7f;
  glass.baseColor = Rgb(1.0f);
  addBox(scene, {0.1f, 0.1f, 0.4f}, {0.9f, 0.9f, 0.5f}, addMaterial(scene, glass), false, "slab");
  Material mirror;
  mirror.kind = MaterialKind::Mirror;
  mirror.baseColor = Rgb(1.0f);
  // A mirror panel just in front of the far wall, facing the camera.
  addQuad(scene, {0.8f, 0.2f, 0.95f}, {0.2f, 0.2f, 0.95f}, {0.2f, 0.8f, 0.95f}, {0.8f, 0.8f, 0.95f},
          addMaterial(scene, mirror), "mirror");
  const Camera camera = lookAt({0.5f, 0.5f, 0.05f}, {0, 0, 1}, {0, 1, 0}, 1.0f);
  const PathRenderResult result = render(scene, camera, 16, 64, 1000);
  const double expected = emission / (1.0 - rho);
  EXPECT_NEAR(meanChannel(result.image, 0), expected, 0.01 * expected);
}

// Integrating sphere (REFERENCES.md): every element sees an emitting cap with the form
// factor A_cap / S, so direct and interreflected irradiance are uniform and a wall of
// albedo rho has radiance rho/pi * (pi L A_cap / S) / (1 - rho). A 1280-face sphere, the
// areas taken from the actual facets.
TEST(Furnace, IntegratingSphereWithAnEmittingCap) {
  const float rho = 0.5f, lamp = 10.0f;
  SceneDescription d;
  const uint32_t wall = addMaterial(d, diffuse(Rgb(rho)));
  const uint32_t cap = addMaterial(d, diffuse(Rgb(rho), Rgb(lamp)));
  test::addIcosphere(d, {0, 0, 0}, 1.0f, 3, wall);
  TriangleGeometry& g = d.geometry;
  double total = 0, emitting = 0;
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    std::swap(g.indices[3 * t + 1], g.indices[3 * t + 2]);  // face inwards
    const Vec3 a = g.positions[g.indices[3 * t]], b = g.positions[g.indices[3 * t + 1]], c = g.positions[g.indices[3 * t + 2]];
    const double area = 0.5 * length(cross(b - a, c - a));
    total += area;
    if ((a.y + b.y + c.y) / 3 > 0.9f) {
      g.materialIds[t] = cap;
      emitting += area;
    }
  }
  // From the centre, looking down at walls only.
  const PathRenderResult result = render(d, lookAt({0, 0, 0}, {0, -1, 0}, {0, 0, 1}, 1.0f), 16, 64, 1000);
  const double expected = rho * lamp * emitting / total / (1.0 - rho);
  EXPECT_NEAR(meanChannel(result.image, 0), expected, 0.01 * expected);
}

// A mirror of reflectance R in a black box that emits L: every pixel on the mirror is R L,
// with no noise at all (one specular bounce to a uniform emitter).
TEST(Mirror, ReflectsItsReflectanceTimesTheEmitter) {
  SceneDescription scene;
  addBox(scene, Vec3(0.0f), Vec3(1.0f), addMaterial(scene, diffuse(Rgb(0.0f), Rgb(2.0f))), true, "room");
  Material mirror;
  mirror.kind = MaterialKind::Mirror;
  mirror.baseColor = {0.9f, 0.5f, 0.2f};
  addQuad(scene, {0.0f, 0.0f, 0.6f}, {1.0f, 0.0f, 0.6f}, {1.0f, 1.0f, 0.6f}, {0.0f, 1.0f, 0.6f}, addMaterial(scene, mirror));
  // The mirror (CCW seen from +z) fills the box's cross-section; the camera looks at it along -z.
  const Camera camera = lookAt({0.5f, 0.5f, 0.9f}, {0, 0, -1}, {0, 1, 0}, 0.5f);
  const PathRenderResult result = render(scene, camera, 8, 4, 5);
  const ImageLayer* beauty = result.image.findLayer("");
  for (size_t p = 0; p < 64; ++p) {
    ASSERT_NEAR(beauty->pixels[4 * p + 0], 1.8f, 1e-5f);
    ASSERT_NEAR(beauty->pixels[4 * p + 1], 1.0f, 1e-5f);
    ASSERT_NEAR(beauty->pixels[4 * p + 2], 0.4f, 1e-5f);
    ASSERT_EQ(beauty->pixels[4 * p + 3], 1.0f);
  }
}

}  // namespace
}  // namespace twopass
