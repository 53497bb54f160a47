// Pass 1 reflects light with each patch's albedo: for a textured patch the texture's mean
// over the patch. A tiled pattern (the kitchen floor's checker repeated across one quad) needs
// the whole footprint: a few fixed points per triangle land on whichever tiles they happen to.
#include <gtest/gtest.h>

#include <cmath>

#include "pass1_solution/element_hierarchy.h"
#include "scene/render_scene.h"
#include "scene/scene_builder.h"
#include "scene/texture_lookup.h"

namespace twopass {
namespace {

// 8 x 8 checker of near-black and white texels, nearest filtering: mean 0.5 per repeat.
Texture checker() {
  Texture t;
  t.width = t.height = 8;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float v = (x + y) % 2 == 0 ? 0.95f : 0.05f;
      t.rgb.insert(t.rgb.end(), {v, v, v});
    }
  t.nearest = true;
  return t;
}

// Brute force: the mean of the texture on a fine grid over the footprint [0, w] x [0, h].
double footprintMean(const Texture& texture, float w, float h) {
  const int n = 1200;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      sum += lookupTexture(texture, {w * (float(i) + 0.5f) / float(n), h * (float(j) + 0.5f) / float(n)}).x;
  return sum / (double(n) * n);
}

TEST(Pass1TexturedAlbedo, PatchAlbedoIsTheTextureMeanOverItsFootprint) {
  // addQuad's UV is (x, y): a w x h quad repeats the texture w x h times, with partial tiles
  // at two edges. Ten sizes, so that no fixed set of points can be lucky on all of them.
  double worst = 0;
  for (int k = 0; k < 10; ++k) {
    const float width = 3.1f + 0.77f * float(k), height = 2.3f + 0.53f * float(k);
    SceneDescription d;
    Material m;
    m.baseColor = Rgb(1.0f);
    m.baseColorTexture = 0;
    d.textures.push_back(checker());
    addQuad(d, {0, 0, 0}, {width, 0, 0}, {width, height, 0}, {0, height, 0}, addMaterial(d, m), "floor");
    const RenderScene scene(std::move(d));
    ElementHierarchy hierarchy;
    hierarchy.build(scene, false);
    ASSERT_EQ(hierarchy.patches().size(), 1u);
    const double expected = footprintMean(scene.description().textures[0], width, height);
    const double albedo = hierarchy.patches()[0].albedo.x;
    worst = std::max(worst, std::fabs(albedo / expected - 1.0));
    EXPECT_NEAR(albedo, expected, 0.015 * expected) << width << " x " << height;
  }
  std::printf("textured patch albedo: worst relative error %.4f over ten sizes\n", worst);
}

}  // namespace
}  // namespace twopass
