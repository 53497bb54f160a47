#include "pass2_gather/mirror_light.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "materials/bsdf.h"
#include "firstpass_image/firstpass_image.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_test_util.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/light_sampler.h"

namespace twopass {
namespace {

// Light reaching a ceiling point of the Cornell box by way of the mirror block's top face,
// by two estimators: next-event estimation through the mirror, and cosine sampling that
// reflects in the top face and hits the lamp. They must agree.
TEST(Pass2MirrorLight, AgreesWithBsdfSamplingThroughOneMirror) {
  const RenderScene scene(pass2test::cornellBoxWithMirrorBlock());
  const Pass1Solution solution = pass2test::solve(scene, 100'000);
  const GatherMixture mixture(solution);
  const LightSampler lights(scene);
  const MirrorLight mirror(scene, lights, mixture);
  const ElementHierarchy& h = solution.hierarchy;
  uint32_t top = kNoIndex;
  for (uint32_t p = 0; p < h.patches().size(); ++p)
    if (mirror.isPlanarMirror(p) && h.patches()[p].normal.y > 0.99f) top = p;
  ASSERT_NE(top, kNoIndex);
  const Patch& tp = h.patches()[top];
  const Vec3 centre = tp.origin + tp.edge1 * 0.5f + tp.edge2 * 0.5f;
  const Ray up{centre + Vec3{0, 0.01f, 0}, Vec3{0, 1, 0}};
  const std::optional<Hit> hit = scene.intersect(up);
  ASSERT_TRUE(hit);
  const SurfacePoint x = scene.surfacePoint(up, *hit);
  const Vec3 wo{0, -1, 0};
  const Bsdf bsdf(MaterialKind::Diffuse, scene.baseColor(x), 1.5f, x.shadingNormal, x.geometricNormal);
  const Vec3 origin = scene.spawnRayOrigin(x, wo);
  MirrorChoice choice;
  choice.count = 1;
  choice.patch[0] = top;
  choice.probability[0] = 1.0f;
  choice.total = 1.0f;
  RandomStream rng(7, 1, 2);
  const int n = 400000;
  double viaLight = 0, viaBsdf = 0;
  uint32_t rays = 0;
  for (int i = 0; i < n; ++i) {
    const float u0 = rng.next1D(), u1 = rng.next1D();
    const Vec2 u2 = rng.next2D();
    if (const auto s = mirror.propose(choice, origin, u0, u1, u2)) {
      const Rgb r = mirror.reflectanceIfVisible(*s, origin, &rays);
      viaLight += luminance(bsdf.evaluate(wo, s->direction) * r * s->light.radiance) / s->pdf;
    }
    const auto b = bsdf.sample(wo, 0.0f, rng.next2D(), TransportMode::Radiance);
    if (!b) continue;
    const Ray r1{scene.spawnRayOrigin(x, b->direction), b->direction};
    const auto h1 = scene.intersect(r1);
    if (!h1) continue;
    const SurfacePoint m = scene.surfacePoint(r1, *h1);
    if (mirror.planarMirrorPatch(m) != top) continue;
    const Bsdf mb(MaterialKind::Mirror, scene.baseColor(m), 1.5f, m.shadingNormal, m.geometricNormal);
    const auto ms = mb.sample(-b->direction, 0.0f, {0, 0}, TransportMode::Radiance);
    if (!ms) continue;
    const Ray r2{scene.spawnRayOrigin(m, ms->direction), ms->direction};
    const auto h2 = scene.intersect(r2);
    if (!h2) continue;
    const SurfacePoint y = scene.surfacePoint(r2, *h2);
    viaBsdf += luminance(b->weight * ms->weight * lights.emittedRadiance(y.triangle, -ms->direction));
  }
  viaLight /= n;
  viaBsdf /= n;
  std::printf("through the mirror: next-event %.5f, BSDF %.5f\n", viaLight, viaBsdf);
  EXPECT_GT(viaBsdf, 0.0);
  EXPECT_NEAR(viaLight, viaBsdf, 0.03 * viaBsdf);
}

// scenes/stress/mirror-room: the emitter is hidden from every diffuse point, all light comes
// through one mirror. Its README's analytic answer: the floor right under the mirror gets
// E = 0.95 x 20000 x 0.04 / 3.6^2 = 58.6 W/m^2 through it, radiance 0.55 E / pi = 10.26. The
// direct layer of a few pixels looking straight down at that point must give it, in both
// modes (measured: 10.256 for both at 256 spp; with the mirror light off, link samples aimed at
// the mirror give 10.250 here, where the mirror fills the view, but not across the room).
TEST(Pass2MirrorLight, GivesTheMirrorRoomsAnalyticFloorRadiance) {
  const RenderScene scene(
      loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "stress" / "mirror-room" / "mirror-room.gltf"));
  const Pass1Solution solution = pass2test::solve(scene, 200'000);
  const Camera down = test::lookAt({1.35f, 1.0f, 2.0f}, {0, -1, 0}, {0, 0, 1}, 0.01f);
  const double expected = 0.55 * 0.95 * 20000.0 * 0.04 / (3.6 * 3.6) / kPi;
  for (const GatherMode mode : {GatherMode::Final, GatherMode::Guided}) {
    const Pass2Settings s = pass2test::pass2Settings(mode, 4, 4, 256, 3);
    const RenderedImage image = pass2test::renderPass2(scene, solution, down, s).image;
    const ImageLayer* direct = image.findLayer("direct");
    ASSERT_NE(direct, nullptr);
    double mean = 0;
    for (size_t p = 0; p < 16; ++p) mean += direct->pixels[3 * p] / 16.0;
    std::printf("%s: direct radiance under the mirror %.3f, analytic %.3f\n", mode == GatherMode::Final ? "final" : "guided",
                mean, expected);
    EXPECT_NEAR(mean, expected, 0.02 * expected);
  }
}

// Pass 1 in the mirror room: 99% of the emitted power dies in the emitter's black tube, so
// after the first bounce the unshot power was already below 1% of the emitted power, and pass
// 1 went on to regular steps averaged from that one-bounce start: its image was 40% dark
// (also at 8x the particles). Now the incremental steps go on until the unshot power is also
// small against what the surfaces have reflected. The check is against guided (unbiased,
// and precise here with the mirror light), over the room camera's image: measured -4.4% at
// 160 x 90 with 1M particles.
TEST(Pass2MirrorLight, FirstPassOfTheMirrorRoomIsNotDark) {
  SceneDescription d =
      loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "stress" / "mirror-room" / "mirror-room.gltf");
  const Camera camera = selectCamera(d, "room");
  const RenderScene scene(std::move(d));
  const Pass1Solution solution = pass2test::solve(scene, 1'000'000);
  FirstPassImageSettings image;
  image.width = 48;
  image.height = 32;
  image.samplesPerPixel = 4;
  const ImageLayer* first = nullptr;
  const RenderedImage firstPass = renderFirstPassImage(scene, solution, camera, image);
  first = firstPass.findLayer("");
  const RenderedImage guided =
      pass2test::renderPass2(scene, solution, camera, pass2test::pass2Settings(GatherMode::Guided, 48, 32, 128, 11)).image;
  const ImageLayer* reference = guided.findLayer("");
  ASSERT_TRUE(first && reference);
  double a = 0, b = 0;
  for (size_t i = 0; i < first->pixels.size(); i += 4) {
    a += first->pixels[i] + first->pixels[i + 1] + first->pixels[i + 2];
    b += reference->pixels[i] + reference->pixels[i + 1] + reference->pixels[i + 2];
  }
  std::printf("mirror room: first-pass image mean / guided %.4f\n", a / b);
  EXPECT_NEAR(a / b, 1.0, 0.10);
}

// Under a depth limit the mirror light may make only paths the gather can make too: from a
// vertex at depth d it ends at the emitter at depth d + 2. At a limit of 2 that is the first
// bounce's light by way of the mirror block, not the second's; counted, the second bounce's
// made the image 2.5% brighter with the technique on than off (z 12 over 16 seeds).
TEST(Pass2MirrorLight, KeepsTheMeanUnderADepthLimit) {
  const RenderScene scene(pass2test::cornellBoxWithMirrorBlock());
  const Pass1Solution solution = pass2test::solve(scene, 100'000);
  pass2test::expectGuidedMeanKeptUnderDepthLimits(scene, solution, 16, 32, 90,
                                                  [](Pass2Settings& s, bool on) { s.mirrorLight = on; });
}

}  // namespace
}  // namespace twopass
