// The volume elements' octree (pass1_solution/volume_elements.h): one root per scattering
// medium over its bounds, eight children of equal volume, points found in the right leaf.
#include <gtest/gtest.h>

#include "../path_tracer/test_scenes.h"
#include "pass1_solution/volume_elements.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

TEST(VolumeElements, OneRootPerScatteringMediumOverItsBounds) {
  SceneDescription d;
  addBox(d, {0, 0, 0}, {4, 3, 2}, addMaterial(d, test::diffuse(Rgb(0.5f))), true, "room");
  addBox(d, {1, 1, 0.5f}, {2, 1.5f, 1}, test::addMediumMaterial(d, test::homogeneous("smoke", Rgb(0.1f), Rgb(0.3f, 0.6f, 0.9f))),
         false, "smoke");
  addBox(d, {3, 1, 0.5f}, {3.5f, 1.5f, 1}, test::addMediumMaterial(d, test::homogeneous("ink", Rgb(1.0f), Rgb(0.0f))), false,
         "ink");
  d.media.push_back(test::homogeneous("air", Rgb(0.0f), Rgb(0.01f)));
  d.sceneMedium = MediumIndex(d.media.size() - 1);
  const RenderScene scene(std::move(d));
  VolumeElements v;
  v.build(scene);
  ASSERT_EQ(v.roots().size(), 3u);
  ASSERT_NE(v.rootOf(0), kNoIndex);
  EXPECT_EQ(v.rootOf(1), kNoIndex);  // ink only absorbs: nothing ever scatters in it
  ASSERT_NE(v.rootOf(2), kNoIndex);
  const VolumeElement& smoke = v.elements()[v.rootOf(0)];
  EXPECT_EQ(smoke.lower, Vec3(1, 1, 0.5f));
  EXPECT_EQ(smoke.upper, Vec3(2, 1.5f, 1));
  const VolumeElement& air = v.elements()[v.rootOf(2)];
  EXPECT_EQ(air.lower, scene.bounds().lower);
  EXPECT_EQ(air.upper, scene.bounds().upper);
  EXPECT_NEAR(v.albedoOf(0).x, 0.75f, 1e-6f);
  EXPECT_NEAR(v.albedoOf(0).z, 0.9f, 1e-6f);

  // Eight children of equal volume tiling the parent; a point lands in the child holding it.
  const uint32_t root = v.rootOf(2);
  const uint32_t first = v.subdivide(root);
  float sum = 0;
  for (uint32_t k = 0; k < 8; ++k) {
    const VolumeElement& c = v.elements()[first + k];
    EXPECT_NEAR(c.volume(), v.elements()[root].volume() / 8, 1e-5f);
    EXPECT_EQ(c.parent, root);
    EXPECT_EQ(c.level, 1);
    EXPECT_EQ(VolumeElements::childContaining(v.elements()[root], c.centre()), int(k));
    sum += c.volume();
  }
  EXPECT_NEAR(sum, v.elements()[root].volume(), 1e-4f);
  v.subdivide(first + 7);
  const Vec3 p(3.9f, 2.9f, 1.9f);
  const uint32_t leaf = v.leafContaining(root, p);
  EXPECT_EQ(v.elements()[leaf].level, 2);
  EXPECT_TRUE(v.elements()[leaf].lower.x <= p.x && p.x <= v.elements()[leaf].upper.x);
  EXPECT_EQ(v.pointIn(leaf, {1, 1, 1}), v.elements()[leaf].upper);
}

TEST(VolumeElements, NoMediaNoElements) {
  SceneDescription d;
  addBox(d, {0, 0, 0}, {1, 1, 1}, addMaterial(d, test::diffuse(Rgb(0.5f))), true, "room");
  const RenderScene scene(std::move(d));
  VolumeElements v;
  v.build(scene);
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(v.rootOf(0), kNoIndex);
}

}  // namespace
}  // namespace twopass
