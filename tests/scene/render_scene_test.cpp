// RenderScene over Embree: hits, normals, areas, surface points, sampling, offsets.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"
#include "scene/render_scene.h"
#include "scene/scene_builder.h"

namespace twopass {
namespace {

// A 2 x 2 square in the plane z = height, facing +z.
SceneDescription squareScene(float height = 0.0f, float halfSize = 1.0f) {
  SceneDescription scene;
  const uint32_t m = addMaterial(scene, Material{});
  addQuad(scene, {-halfSize, -halfSize, height}, {halfSize, -halfSize, height}, {halfSize, halfSize, height},
          {-halfSize, halfSize, height}, m);
  return scene;
}

TEST(RenderScene, HitsTheSquareAtTheRightDistanceAndPoint) {
  const RenderScene scene(squareScene());
  const Ray down{{0.3f, -0.2f, 5.0f}, {0, 0, -1}};
  const auto hit = scene.intersect(down);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 5.0f, 1e-5f);
  const SurfacePoint p = scene.surfacePoint(down, *hit);
  EXPECT_NEAR(p.position.x, 0.3f, 1e-6f);
  EXPECT_NEAR(p.position.y, -0.2f, 1e-6f);
  EXPECT_NEAR(p.position.z, 0.0f, 1e-6f);
  EXPECT_TRUE(p.frontFace);
  EXPECT_FLOAT_EQ(p.geometricNormal.z, 1.0f);
  EXPECT_FLOAT_EQ(p.shadingNormal.z, 1.0f);
  // UVs of addQuad: (x, y) in [-1, 1] maps to ((x + 1) / 2, (y + 1) / 2).
  EXPECT_NEAR(p.uv.x, 0.65f, 1e-6f);
  EXPECT_NEAR(p.uv.y, 0.4f, 1e-6f);

  const Ray up{{0.3f, -0.2f, -2.0f}, {0, 0, 1}};
  const auto back = scene.intersect(up);
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR(back->t, 2.0f, 1e-5f);
  EXPECT_FALSE(scene.surfacePoint(up, *back).frontFace);
}

TEST(RenderScene, DistanceIsInUnitsOfTheDirectionLength) {
  const RenderScene scene(squareScene());
  const auto hit = scene.intersect({{0, 0, 4}, {0, 0, -2}});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 2.0f, 1e-5f);
}

TEST(RenderScene, MissesAndRespectsTMax) {
  const RenderScene scene(squareScene());
  EXPECT_FALSE(scene.intersect({{1.5f, 0, 5}, {0, 0, -1}}).has_value());
  EXPECT_FALSE(scene.intersect({{0, 0, 5}, {0, 0, 1}}).has_value());
  EXPECT_FALSE(scene.intersect({{0, 0, 5}, {0, 0, -1}, 4.9f}).has_value());
  EXPECT_TRUE(scene.intersect({{0, 0, 5}, {0, 0, -1}, 5.1f}).has_value());
  EXPECT_TRUE(scene.occluded({{0, 0, 5}, {0, 0, -1}, 5.1f}));
  EXPECT_FALSE(scene.occluded({{0, 0, 5}, {0, 0, -1}, 4.9f}));
  EXPECT_FALSE(scene.occluded({{1.5f, 0, 5}, {0, 0, -1}}));
}

TEST(RenderScene, NearestOfTwoSurfacesWins) {
  SceneDescription d = squareScene(0.0f);
  const uint32_t m = addMaterial(d, Material{});
  addQuad(d, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, m, "upper");
  const RenderScene scene(std::move(d));
  const auto hit = scene.intersect({{0.1f, 0.1f, 3}, {0, 0, -1}});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 2.0f, 1e-5f);
  EXPECT_GE(hit->triangle, 2u);
  EXPECT_EQ(scene.surfacePoint({{0.1f, 0.1f, 3}, {0, 0, -1}}, *hit).material, m);
}

TEST(RenderScene, TriangleNormalsAndAreas) {
  SceneDescription d;
  const uint32_t m = addMaterial(d, Material{});
  addTriangle(d, {0, 0, 0}, {0, 3, 0}, {0, 0, 4}, m);  // right triangle in x = 0, legs 3 and 4
  const RenderScene scene(std::move(d));
  EXPECT_NEAR(scene.triangleArea(0), 6.0f, 1e-6f);
  const Vec3 n = scene.triangleNormal(0);
  EXPECT_NEAR(n.x, 1.0f, 1e-6f);
  EXPECT_NEAR(n.y, 0.0f, 1e-6f);
  EXPECT_NEAR(n.z, 0.0f, 1e-6f);
  EXPECT_EQ(scene.triangleCount(), 1u);
}

TEST(RenderScene, ShadingNormalIsInterpolatedAndKeptOnTheFrontSide) {
  SceneDescription d;
  const uint32_t m = addMaterial(d, Material{});
  addTriangle(d, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, m);
  // Vertex normals tilted, and deliberately pointing to the back side.
  const Vec3 a = normalize(Vec3(1, 0, -1)), b = normalize(Vec3(-1, 0, -1));
  d.geometry.normals = {a, b, Vec3(0, 0, -1)};
  const RenderScene scene(std::move(d));
  const Ray ray{{0.5f, 0.25f, 1}, {0, 0, -1}};
  const auto hit = scene.intersect(ray);
  ASSERT_TRUE(hit.has_value());
  const SurfacePoint p = scene.surfacePoint(ray, *hit);
  // Barycentrics (0.25, 0.5, 0.25) for (a, b, -z); the interpolated normal points to the
  // back and must come out negated, on the geometric normal's (+z) side.
  const Vec3 expected = -normalize(a * 0.25f + b * 0.5f + Vec3(0, 0, -0.25f));
  EXPECT_NEAR(p.shadingNormal.x, expected.x, 1e-5f);
  EXPECT_NEAR(p.shadingNormal.y, expected.y, 1e-5f);
  EXPECT_NEAR(p.shadingNormal.z, expected.z, 1e-5f);
  EXPECT_GT(p.shadingNormal.z, 0.0f);
  EXPECT_NEAR(length(p.shadingNormal), 1.0f, 1e-6f);
}

TEST(RenderScene, UniformTrianglePointsHaveTheCentroidAsMeanAndStayInside) {
  SceneDescription d;
  const uint32_t m = addMaterial(d, Material{});
  addTriangle(d, {0, 0, 0}, {4, 0, 0}, {0, 2, 0}, m);
  const RenderScene scene(std::move(d));
  Vec3 sum{0.0f};
  int inLowerHalf = 0;  // y < 1: 3/4 of the area
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    RandomStream rng(7, uint64_t(i), 0);
    float b1, b2;
    const Vec3 p = scene.sampleTrianglePoint(0, rng.next2D(), &b1, &b2);
    ASSERT_GE(b1, 0.0f);
    ASSERT_GE(b2, 0.0f);
    ASSERT_LE(b1 + b2, 1.0f + 1e-6f);
    ASSERT_NEAR(p.x, 4 * b1, 1e-5f);
    ASSERT_NEAR(p.y, 2 * b2, 1e-5f);
    sum += p;
    inLowerHalf += p.y < 1.0f;
  }
  EXPECT_NEAR(sum.x / n, 4.0f / 3.0f, 0.01f);
  EXPECT_NEAR(sum.y / n, 2.0f / 3.0f, 0.005f);
  EXPECT_NEAR(double(inLowerHalf) / n, 0.75, 0.004);
}

TEST(RenderScene, RejectsEmptyAndInconsistentScenes) {
  EXPECT_THROW(RenderScene{SceneDescription{}}, InputError);
  SceneDescription badMaterial = squareScene();
  badMaterial.geometry.materialIds[1] = 5;
  EXPECT_THROW(RenderScene{std::move(badMaterial)}, InputError);
  SceneDescription badIndex = squareScene();
  badIndex.geometry.indices[2] = 99;
  EXPECT_THROW(RenderScene{std::move(badIndex)}, InputError);
}

// Far from the origin a float position rounds to a spacing of ~1 mm; a continuation ray
// started at the hit point itself can hit its own triangle again. The Wächter-Binder
// offset must clear the surface both for reflection and for transmission.
TEST(RenderScene, OffsetRayOriginAvoidsSelfIntersectionFarFromTheOrigin) {
  const float far = 1.0e4f;
  SceneDescription d;
  const uint32_t m = addMaterial(d, Material{});
  // A large tilted quad near (1e4, 1e4, 1e4) so no coordinate is exactly representable.
  const Vec3 c{far, far, far};
  const Vec3 e1 = normalize(Vec3(1, 0.3f, 0.2f)) * 50.0f;
  const Vec3 e2 = normalize(cross(Vec3(0.1f, 0.2f, 1), e1)) * 50.0f;
  addQuad(d, c - e1 - e2, c + e1 - e2, c + e1 + e2, c - e1 + e2, m);
  const RenderScene scene(std::move(d));
  const Vec3 n = scene.triangleNormal(0);

  int naiveSelfHits = 0, offsetSelfHits = 0, primaryHits = 0;
  for (int i = 0; i < 20000; ++i) {
    RandomStream rng(3, uint64_t(i), 0);
    const Vec2 u = rng.next2D();
    const Vec3 target = c + e1 * (1.6f * u.x - 0.8f) + e2 * (1.6f * u.y - 0.8f);
    const Vec3 origin = target + normalize(n + e1 * (0.02f * (rng.next1D() - 0.5f))) * 30.0f;
    const Ray primary{origin, normalize(target - origin)};
    const auto hit = scene.intersect(primary);
    if (!hit) continue;
    ++primaryHits;
    const SurfacePoint p = scene.surfacePoint(primary, *hit);
    // Reflected direction (near grazing some of the time) and a transmitted one.
    const Vec2 v = rng.next2D();
    const Vec3 tangent = normalize(e1 * (v.x - 0.5f) + e2 * (v.y - 0.5f));
    const Vec3 reflected = normalize(tangent + n * (0.001f + 0.3f * rng.next1D()));
    const Vec3 transmitted = normalize(tangent - n * (0.001f + 0.3f * rng.next1D()));
    for (const Vec3 dir : {reflected, transmitted}) {
      naiveSelfHits += scene.intersect({p.position, dir}).has_value();
      offsetSelfHits += scene.intersect({offsetRayOrigin(p.position, p.geometricNormal, dir), dir}).has_value();
    }
  }
  EXPECT_GT(primaryHits, 19000);
  EXPECT_EQ(offsetSelfHits, 0);
  // The test is only meaningful if the naive origin really does self-intersect here.
  EXPECT_GT(naiveSelfHits, 100);
}

// spawnRayOrigin must end on the side the ray leaves into, for either side, on tilted
// triangles at any magnitude (its in-plane step must not undo the normal offset).
TEST(RenderScene, SpawnRayOriginLeavesOnTheDirectionSide) {
  for (float far : {0.3f, 7.0f, 1.0e4f}) {
    SceneDescription d;
    const uint32_t m = addMaterial(d, Material{});
    const Vec3 c{far, 0.6f * far, -0.8f * far};
    addTriangle(d, c + Vec3(0.3f, 0.01f, 0.02f), c + Vec3(-0.1f, 0.25f, 0.05f), c + Vec3(0.02f, -0.07f, 0.31f), m);
    const RenderScene scene(std::move(d));
    const Vec3 n = scene.triangleNormal(0);
    const Vec3 v0 = scene.description().geometry.positions[0];
    for (int i = 0; i < 2000; ++i) {
      RandomStream rng(11, uint64_t(i), 0);
      SurfacePoint p;
      p.triangle = 0;
      p.geometricNormal = n;
      p.position = scene.sampleTrianglePoint(0, rng.next2D());
      const double before = dot(p.position - v0, n);
      const double above = dot(scene.spawnRayOrigin(p, n) - v0, n);
      const double below = dot(scene.spawnRayOrigin(p, -n) - v0, n);
      ASSERT_GT(above, before) << "at " << far;
      ASSERT_LT(below, before) << "at " << far;
    }
  }
}

// Far from the origin a hit point near a room's edge rounds onto the neighbouring wall's
// plane; a ray spawned from it into the room must not hit that wall at distance zero.
TEST(RenderScene, SpawnRayOriginClearsTheNeighbourAtAnEdgeFarAway) {
  const Vec3 offset{1.0e4f, -1.0e4f, 1.0e4f};
  SceneDescription d;
  addBox(d, offset, offset + Vec3(1.0f), addMaterial(d, Material{}), true, "room");
  const RenderScene scene(std::move(d));
  int zeroDistanceHits = 0, naiveZeroDistanceHits = 0, edgePoints = 0;
  for (int i = 0; i < 4000; ++i) {
    RandomStream rng(12, uint64_t(i), 0);
    // Points on the floor (y = lower) exactly on the x = upper wall plane, rays into the room.
    SurfacePoint p;
    p.position = offset + Vec3(1.0f, 0.0f, 0.05f + 0.9f * rng.next1D());
    const Ray probe{p.position + Vec3(-0.01f, 0.5f, 0.0f), Vec3(0.0f, -1.0f, 0.0f)};
    const auto floorHit = scene.intersect(probe);
    ASSERT_TRUE(floorHit.has_value());
    p = scene.surfacePoint(probe, *floorHit);
    if (p.geometricNormal.y < 0.5f) continue;  // the probe found the wall, not the floor
    p.position.x = offset.x + 1.0f;            // exactly on the wall plane, as rounding can do
    ++edgePoints;
    const Vec2 u = rng.next2D();
    const Vec3 dir = normalize(Vec3(-u.x, 0.2f + u.y, u.x - 0.5f));  // up and away from the wall
    const auto hit = scene.intersect({scene.spawnRayOrigin(p, dir), dir});
    zeroDistanceHits += hit && hit->t < 0.01f;
    const auto naive = scene.intersect({offsetRayOrigin(p.position, p.geometricNormal, dir), dir});
    naiveZeroDistanceHits += naive && naive->t < 0.01f;
  }
  EXPECT_GT(edgePoints, 3000);
  EXPECT_EQ(zeroDistanceHits, 0);
  EXPECT_GT(naiveZeroDistanceHits, edgePoints / 2);  // the failure this guards against
}

TEST(RenderScene, OffsetRayOriginMovesTowardsTheDirectionSide) {
  const Vec3 p{0.5f, 1000.0f, -2000.0f};
  const Vec3 n{0, 0, 1};
  EXPECT_GT(offsetRayOrigin(p, n, {0, 1, 1}).z, p.z);
  EXPECT_LT(offsetRayOrigin(p, n, {0, 1, -1}).z, p.z);
  EXPECT_GT(offsetRayOrigin(p, -n, {0, 1, 1}).z, p.z);
  // Near the origin a small fixed offset is used.
  const Vec3 small = offsetRayOrigin({0, 0, 0}, n, n);
  EXPECT_GT(small.z, 0.0f);
  EXPECT_LT(small.z, 1e-4f);
}

}  // namespace
}  // namespace twopass
