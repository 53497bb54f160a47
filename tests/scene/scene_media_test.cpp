// The media a path meets (scene/scene_media.h): the stack rule for nested and touching
// volumes, the media a point is found in, the filling medium clipped to the scene's bounds,
// and shadow-ray transmittance through index-matched boundaries.
#include "scene/scene_media.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scene/scene_builder.h"
#include "tests/path_tracer/test_scenes.h"

namespace twopass {
namespace {

using test::addMediumMaterial;
using test::diffuse;
using test::homogeneous;

TEST(MediumStack, TheInnermostMediumWins) {
  MediumStack stack(7);
  EXPECT_EQ(stack.current(), 7u);  // the filling medium outside every volume
  stack.enter(1);
  stack.enter(2);
  EXPECT_EQ(stack.current(), 2u);
  stack.leave(2);
  EXPECT_EQ(stack.current(), 1u);
  stack.leave(1);
  EXPECT_EQ(stack.current(), 7u);
}

TEST(MediumStack, TouchingVolumesHandOverInEitherOrder) {
  // A path from volume 1 into volume 2 through their shared face meets the two boundaries in
  // either order; both orders end in volume 2.
  MediumStack leaveFirst, enterFirst;
  leaveFirst.enter(1);
  enterFirst.enter(1);
  leaveFirst.leave(1);
  leaveFirst.enter(2);
  enterFirst.enter(2);
  enterFirst.leave(1);
  EXPECT_EQ(leaveFirst.current(), 2u);
  EXPECT_EQ(enterFirst.current(), 2u);
  EXPECT_EQ(enterFirst.depth(), 1);
}

TEST(MediumStack, AnUnmatchedLeaveAndAnOverflowChangeNothing) {
  MediumStack stack;
  stack.leave(3);  // a path that leaked into a volume through a crack leaves it
  EXPECT_EQ(stack.current(), kVacuum);
  for (int i = 0; i < MediumStack::kCapacity + 3; ++i) stack.enter(MediumIndex(i));
  EXPECT_EQ(stack.depth(), MediumStack::kCapacity);
  EXPECT_EQ(stack.current(), MediumIndex(MediumStack::kCapacity - 1));
  stack.enter(kVacuum);
  EXPECT_EQ(stack.depth(), MediumStack::kCapacity);
}

// A room [0,4]^3 (inward walls) holding a fog box [1,3]^3 around a smaller wine box
// [1.5,2.5]^3, and a clear box [3,3.5]x[1,2]x[1,2] touching the fog box's +x face.
SceneDescription nestedVolumes() {
  SceneDescription scene;
  addBox(scene, Vec3(0.0f), Vec3(4.0f), addMaterial(scene, diffuse(Rgb(0.5f))), true, "room");
  addBox(scene, Vec3(1.0f), Vec3(3.0f),
         addMediumMaterial(scene, homogeneous("fog", Rgb(0.1f), Rgb(0.5f))), false, "fog");
  addBox(scene, Vec3(1.5f), Vec3(2.5f),
         addMediumMaterial(scene, homogeneous("wine", Rgb(2.0f, 8.0f, 8.0f), Rgb(0.0f))), false, "wine");
  addBox(scene, Vec3(3.0f, 1.0f, 1.0f), Vec3(3.5f, 2.0f, 2.0f),
         addMediumMaterial(scene, homogeneous("clear", Rgb(0.0f), Rgb(0.0f))), false, "clear");
  scene.media.push_back(homogeneous("air", Rgb(0.0f), Rgb(0.01f)));
  scene.sceneMedium = 3;
  return scene;
}

TEST(SceneMedia, APointIsFoundInItsInnermostVolume) {
  const RenderScene scene(nestedVolumes());
  const SceneMedia media(scene);
  ASSERT_TRUE(media.any());
  EXPECT_EQ(media.stackAt({0.5f, 0.5f, 0.5f}).current(), 3u);  // room air
  EXPECT_EQ(media.stackAt({1.2f, 1.2f, 1.2f}).current(), 0u);  // fog
  const MediumStack inWine = media.stackAt({2.0f, 2.0f, 2.0f});
  EXPECT_EQ(inWine.current(), 1u);
  EXPECT_EQ(inWine.depth(), 2);  // wine inside fog: leaving the wine leads back to the fog
  MediumStack leftWine = inWine;
  leftWine.leave(1);
  EXPECT_EQ(leftWine.current(), 0u);
  EXPECT_EQ(media.stackAt({3.25f, 1.5f, 1.5f}).current(), 2u);  // the touching clear box
  EXPECT_EQ(media.stackAt({-1.0f, 2.0f, 2.0f}).current(), 3u);   // outside everything: the filling medium
}

TEST(SceneMedia, AScenesWithoutMediaIsVacuum) {
  SceneDescription plain;
  addBox(plain, Vec3(0.0f), Vec3(1.0f), addMaterial(plain, diffuse(Rgb(0.5f))), true);
  const RenderScene scene(std::move(plain));
  const SceneMedia media(scene);
  EXPECT_FALSE(media.any());
  EXPECT_EQ(media.stackAt({0.5f, 0.5f, 0.5f}).current(), kVacuum);
}

TEST(SceneMedia, TheFillingMediumEndsAtTheScenesBounds) {
  const RenderScene scene(nestedVolumes());
  const SceneMedia media(scene);
  // From inside the room towards +x with no surface given: up to the bounds at x = 4.
  const MediumSegment inside = media.segment(3, Ray{{1.0f, 0.5f, 0.5f}, {2.0f, 0.0f, 0.0f}}, kInfinity);
  EXPECT_FLOAT_EQ(inside.begin, 0.0f);
  EXPECT_FLOAT_EQ(inside.end, 1.5f);  // in units of |direction| = 2
  // From outside, crossing the bounds: only the part inside.
  const MediumSegment crossing = media.segment(3, Ray{{-2.0f, 1.0f, 1.0f}, {1.0f, 0.0f, 0.0f}}, 10.0f);
  EXPECT_FLOAT_EQ(crossing.begin, 2.0f);
  EXPECT_FLOAT_EQ(crossing.end, 6.0f);
  EXPECT_TRUE(media.segment(3, Ray{{-2.0f, 5.0f, 1.0f}, {1.0f, 0.0f, 0.0f}}, kInfinity).empty());
  // A volume medium: all of the ray up to its surface; vacuum: nothing.
  const MediumSegment volume = media.segment(0, Ray{{2.0f, 2.0f, 2.0f}, {1.0f, 0.0f, 0.0f}}, 0.5f);
  EXPECT_FLOAT_EQ(volume.end, 0.5f);
  EXPECT_TRUE(media.segment(kVacuum, Ray{{2.0f, 2.0f, 2.0f}, {1.0f, 0.0f, 0.0f}}, 0.5f).empty());
}

TEST(SceneMedia, ShadowRaysPassIndexMatchedBoundariesWithBeerLambert) {
  const RenderScene scene(nestedVolumes());
  const SceneMedia media(scene);
  // Along y = z = 2 from x = 0.5 (room air) to x = 3.75 (room air again): 0.5 m air, 0.5 m
  // fog, 1 m wine, 0.5 m fog, 0.75 m air (the clear box is at y, z < 2).
  const Vec3 from{0.5f, 2.0f, 2.0f}, to{3.75f, 2.0f, 2.0f};
  uint32_t rays = 0;
  const Rgb tr = media.transmittance(Ray{from, to - from, 1.0f}, media.stackAt(from), rays);
  const Rgb expected{std::exp(-(0.01f * 1.25f + 0.6f * 1.0f + 2.0f)), std::exp(-(0.01f * 1.25f + 0.6f + 8.0f)),
                     std::exp(-(0.01f * 1.25f + 0.6f + 8.0f))};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(tr[c] / expected[c], 1.0f, 1e-4f) << c;
  EXPECT_EQ(rays, 5u);  // four boundaries crossed, then the free end
  // An opaque surface on the way blocks: through the room's wall.
  EXPECT_EQ(media.transmittance(Ray{from, {-1.0f, 0.0f, 0.0f}, 1.0f}, media.stackAt(from), rays), Rgb(0.0f));
}

}  // namespace
}  // namespace twopass
