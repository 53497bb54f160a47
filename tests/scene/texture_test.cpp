// Texture lookups with glTF conventions and base colour through RenderScene.
#include <gtest/gtest.h>

#include "scene/render_scene.h"
#include "scene/scene_builder.h"
#include "scene/texture_lookup.h"

namespace twopass {
namespace {

// 2 x 2 texture: row 0 (top) red, green; row 1 (bottom) blue, white.
Texture quadrantTexture(bool nearest, TextureWrap wrap = TextureWrap::Repeat) {
  Texture t;
  t.width = 2;
  t.height = 2;
  t.rgb = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  t.nearest = nearest;
  t.wrapS = t.wrapT = wrap;
  return t;
}

void expectRgb(Rgb actual, Rgb expected, float tolerance = 1e-6f) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

TEST(Texture, UvZeroIsTheTopLeftTexel) {
  const Texture t = quadrantTexture(true);
  expectRgb(lookupTexture(t, {0.1f, 0.1f}), {1, 0, 0});
  expectRgb(lookupTexture(t, {0.9f, 0.1f}), {0, 1, 0});
  expectRgb(lookupTexture(t, {0.1f, 0.9f}), {0, 0, 1});
  expectRgb(lookupTexture(t, {0.9f, 0.9f}), {1, 1, 1});
}

TEST(Texture, BilinearAtTexelCentresAndBetweenThem) {
  const Texture t = quadrantTexture(false, TextureWrap::ClampToEdge);
  expectRgb(lookupTexture(t, {0.25f, 0.25f}), {1, 0, 0});
  expectRgb(lookupTexture(t, {0.75f, 0.75f}), {1, 1, 1});
  expectRgb(lookupTexture(t, {0.5f, 0.5f}), {0.5f, 0.5f, 0.5f});
  expectRgb(lookupTexture(t, {0.5f, 0.25f}), {0.5f, 0.5f, 0});
  // Clamped: beyond the left edge stays the left column's colour.
  expectRgb(lookupTexture(t, {-3.0f, 0.25f}), {1, 0, 0});
}

TEST(Texture, RepeatWrapsAndBlendsAcrossTheSeam) {
  const Texture t = quadrantTexture(false, TextureWrap::Repeat);
  expectRgb(lookupTexture(t, {1.25f, 2.25f}), {1, 0, 0});
  expectRgb(lookupTexture(t, {-0.75f, 0.25f}), {1, 0, 0});
  // At u = 0 the left and right columns meet half-and-half.
  expectRgb(lookupTexture(t, {0.0f, 0.25f}), {0.5f, 0.5f, 0});
}

TEST(Texture, WrapIndexModes) {
  EXPECT_EQ(wrapTexelIndex(-1, 4, TextureWrap::Repeat), 3);
  EXPECT_EQ(wrapTexelIndex(9, 4, TextureWrap::Repeat), 1);
  EXPECT_EQ(wrapTexelIndex(-1, 4, TextureWrap::ClampToEdge), 0);
  EXPECT_EQ(wrapTexelIndex(9, 4, TextureWrap::ClampToEdge), 3);
  // Mirrored: 0 1 2 3 3 2 1 0 0 1 ...
  EXPECT_EQ(wrapTexelIndex(4, 4, TextureWrap::MirroredRepeat), 3);
  EXPECT_EQ(wrapTexelIndex(7, 4, TextureWrap::MirroredRepeat), 0);
  EXPECT_EQ(wrapTexelIndex(8, 4, TextureWrap::MirroredRepeat), 0);
  EXPECT_EQ(wrapTexelIndex(-1, 4, TextureWrap::MirroredRepeat), 0);
  EXPECT_EQ(wrapTexelIndex(-2, 4, TextureWrap::MirroredRepeat), 1);
}

TEST(Texture, BaseColorMultipliesFactorAndTexture) {
  SceneDescription d;
  Material m;
  m.baseColor = {0.5f, 0.5f, 0.5f};
  m.baseColorTexture = 0;
  d.textures.push_back(quadrantTexture(true));
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, addMaterial(d, m));
  const RenderScene scene(std::move(d));
  // addQuad's UV (u, v) = (x, y): the point (0.9, 0.1) reads the top-right texel (green).
  const Ray ray{{0.9f, 0.1f, 1}, {0, 0, -1}};
  const auto hit = scene.intersect(ray);
  ASSERT_TRUE(hit.has_value());
  expectRgb(scene.baseColor(scene.surfacePoint(ray, *hit)), {0, 0.5f, 0}, 1e-5f);
}

}  // namespace
}  // namespace twopass
