// Light leaks (twopass issue #3, METHOD.md section 5): two rooms share one floor, ceiling and
// long-wall polygon under a dividing wall (scenes/stress/light-leak/). Pass 1 must keep the
// dark room exactly black, keep the lit floor right up to the wall at the path tracer's
// level (no dark band one element wide), stay deterministic, and refine only along contact
// lines (the Cornell box's block footprints), not everywhere.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <filesystem>

#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/occluder_split.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_test_scenes.h"
#include "path_tracer/path_integrator.h"
#include "scene/camera_rays.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass {
namespace {

constexpr float kWallX0 = 3.9f, kWallX1 = 4.1f;  // the dividing wall (README.md)

SceneDescription lightLeakScene() {
  return loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes/stress/light-leak/light-leak.gltf");
}

const Camera& cameraNamed(const RenderScene& scene, const std::string& name) {
  for (const Camera& c : scene.description().cameras)
    if (c.name == name) return c;
  throw std::runtime_error("no camera " + name);
}

double sumRgb(const RenderedImage& image) {
  const ImageLayer* beauty = image.findLayer("");
  double sum = 0;
  for (size_t i = 0; i < beauty->pixels.size(); ++i)
    if (i % 4 != 3) sum += beauty->pixels[i];
  return sum;
}

// Smallest and largest world x over an element's corners.
void xRange(const ElementHierarchy& h, uint32_t element, float* lo, float* hi) {
  Vec3 corners[4];
  const int n = h.elementCorners(element, corners);
  *lo = kInfinity, *hi = -kInfinity;
  for (int k = 0; k < n; ++k) *lo = std::min(*lo, corners[k].x), *hi = std::max(*hi, corners[k].x);
}

TEST(LightLeakGuards, AWallStandingOnAQuadCrossesItAndOnlyTheChildrenUnderIt) {
  const RenderScene scene(lightLeakScene());
  ElementHierarchy h;
  h.build(scene, true);
  computeLeakGuards(h, scene);
  // The floor: the patch whose normal points up.
  uint32_t floor = kNoIndex;
  for (uint32_t p = 0; p < h.patches().size(); ++p)
    if (h.patches()[p].normal.y > 0.99f && h.patches()[p].area > 30) floor = p;
  ASSERT_NE(floor, kNoIndex);
  EXPECT_EQ(h.elements()[floor].occluderState, kOccluderCrossed);
  // Two levels down (16 elements, 2 m x 1 m): crossed exactly where the wall's x range meets
  // the element's, clear elsewhere (the room's walls on the patch's outer edges do not count).
  const uint32_t first = h.subdivide(floor);
  int crossed = 0;
  for (uint32_t c = first; c < first + 4; ++c) {
    const uint32_t grandChildren = h.subdivide(c);
    for (uint32_t g = grandChildren; g < grandChildren + 4; ++g) {
      float lo, hi;
      xRange(h, g, &lo, &hi);
      uint64_t rays = 0;
      const bool underWall = lo < kWallX1 && hi > kWallX0;
      EXPECT_EQ(elementCrossedByGeometry(scene, h, g, &rays), underWall) << "x " << lo << ".." << hi;
      EXPECT_GE(rays, 1u);
      crossed += underWall;
    }
  }
  EXPECT_EQ(crossed, 8);  // the columns x 2..4 and 4..6 hold the wall's foot
}

TEST(LightLeakGuards, SomethingHoveringAboveAQuadDoesNotCrossIt) {
  // A 1 m floor with a 0.5 m board 1 cm above it: the test ray runs 1e-4 of the element size
  // (0.2 mm) above the floor, under the board. Standing on the floor (touching it), it crosses.
  for (const float gap : {0.01f, 0.0f}) {
    SceneDescription d;
    const uint32_t white = addMaterial(d, pass1test::diffuse(Rgb(0.5f)));
    addQuad(d, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, white, "floor");
    addBox(d, {0.25f, gap, 0.25f}, {0.75f, gap + 0.02f, 0.75f}, white, false, "board");
    const RenderScene scene(std::move(d));
    ElementHierarchy h;
    h.build(scene, false);
    computeLeakGuards(h, scene);
    EXPECT_EQ(h.elements()[0].occluderState, gap > 0 ? kOccluderClear : kOccluderCrossed) << "gap " << gap;
  }
}

// Pass 1 decides the cluster flags on first use (LazyClusterReceivers): asked in any order,
// from several threads, they are the flags computed all at once, and a cluster asked about
// alone tests only its own subtree.
TEST(LightLeakGuards, FlagsDecidedOnFirstUseAreTheFlagsComputedAtOnce) {
  const RenderScene scene(lightLeakScene());
  ElementHierarchy eager;
  eager.build(scene, true);
  computeLeakGuards(eager, scene);
  ElementHierarchy h;
  h.build(scene, true);
  const uint32_t count = uint32_t(h.clusters().size());
  ASSERT_GT(count, 2u);
  {
    const LazyClusterReceivers lazy(scene, h);
    // A leaf cluster alone: its decision asks nothing of the others.
    uint32_t leaf = 0;
    while (h.clusters()[leaf].firstChild != kNoIndex) ++leaf;
    EXPECT_EQ(lazy.mayReceive(leaf), eager.clusterMayReceive(leaf));
    const std::vector<uint8_t> decided = lazy.decided();
    for (uint32_t c = 0; c < count; ++c)
      if (c != leaf) {
        EXPECT_EQ(decided[c], 0) << "cluster " << c << " was decided without being asked";
      }
  }
  const LazyClusterReceivers lazy(scene, h);
  tbb::parallel_for(uint32_t(0), count, [&](uint32_t k) {
    const uint32_t c = count - 1 - k;  // top-down the other way round
    EXPECT_EQ(lazy.mayReceive(c), eager.clusterMayReceive(c)) << "cluster " << c;
  });
  EXPECT_GT(lazy.rays(), 0u);
}

TEST(LightLeakGuards, ClustersWhoseMembersCannotSeeEachOtherNeverReceive) {
  const RenderScene scene(lightLeakScene());
  ElementHierarchy h;
  h.build(scene, true);
  computeLeakGuards(h, scene);
  const auto& order = h.clusterPatchOrder();
  ASSERT_FALSE(h.clusters().empty());
  for (uint32_t c = 0; c < h.clusters().size(); ++c) {
    const Cluster& cluster = h.clusters()[c];
    // Small scene: every member pair is tested, so the flag is exactly "all pairs see each
    // other and no member is crossed".
    bool expected = true;
    bool lit = false, dark = false;
    for (uint32_t i = cluster.firstPatch; i < cluster.firstPatch + cluster.patchCount; ++i) {
      const uint32_t p = order[i];
      expected &= h.elements()[p].occluderState == kOccluderClear;
      float lo, hi;
      xRange(h, p, &lo, &hi);
      lit |= hi <= kWallX0;
      dark |= lo >= kWallX1;
      for (uint32_t j = i + 1; j < cluster.firstPatch + cluster.patchCount; ++j) {
        uint64_t rays = 0;
        expected &= patchesSeeEachOther(scene, h, p, order[j], &rays);
      }
    }
    if (cluster.firstChild != kNoIndex)
      expected &= h.clusterMayReceive(cluster.firstChild) && h.clusterMayReceive(cluster.firstChild + 1);
    EXPECT_EQ(h.clusterMayReceive(c), expected) << "cluster " << c;
    if (lit && dark) {
      EXPECT_FALSE(h.clusterMayReceive(c)) << "cluster " << c << " spans both rooms";
    }
  }
  // The lit room's west wall and the wall's west face see each other: not every cluster fails.
  uint64_t rays = 0;
  uint32_t west = kNoIndex, wallWest = kNoIndex;
  for (uint32_t p = 0; p < h.patches().size(); ++p) {
    float lo, hi;
    xRange(h, p, &lo, &hi);
    if (hi < 0.01f) west = p;
    if (lo > kWallX0 - 0.01f && hi < kWallX0 + 0.01f) wallWest = p;
  }
  ASSERT_NE(west, kNoIndex);
  ASSERT_NE(wallWest, kNoIndex);
  EXPECT_TRUE(patchesSeeEachOther(scene, h, west, wallWest, &rays));
}

TEST(LightLeak, DarkRoomStaysExactlyBlack) {
  const RenderScene scene(lightLeakScene());
  Pass1Settings settings;
  settings.particles = 100'000;  // the scene library test's count
  const Pass1Solution s = solvePass1(scene, settings);
  // No leaf that lies wholly east of the wall's west face (under the wall or in the dark
  // room) holds any light: no path reaches it.
  const ElementHierarchy& h = s.hierarchy;
  size_t darkLeaves = 0;
  for (uint32_t e = 0; e < h.elements().size(); ++e) {
    if (!h.elements()[e].isLeaf() || !h.patches()[h.elements()[e].patch].diffuse) continue;
    float lo, hi;
    xRange(h, e, &lo, &hi);
    if (lo < kWallX0 + 1e-4f) continue;
    ++darkLeaves;
    ASSERT_TRUE(isBlack(s.irradiance[e])) << "leaf " << e << " x " << lo << ".." << hi << " irradiance "
                                          << luminance(s.irradiance[e]);
  }
  EXPECT_GT(darkLeaves, 10u);
  for (const bool smooth : {true, false}) {
    FirstPassImageSettings image;
    image.width = 24;
    image.height = 16;
    image.samplesPerPixel = 1;
    image.smooth = smooth;
    EXPECT_EQ(sumRgb(renderFirstPassImage(scene, s, cameraNamed(scene, "dark_room"), image)), 0.0)
        << (smooth ? "smooth" : "flat");
    EXPECT_GT(sumRgb(renderFirstPassImage(scene, s, cameraNamed(scene, "lit_room"), image)), 1.0);
  }
}

// Floor radiance seen from above in strips of x next to the wall, first pass (smooth and
// flat) against the path tracer, the same pixels (centre rays that hit the floor).
TEST(LightLeak, LitFloorNextToTheWallMatchesThePathTracer) {
  const RenderScene scene(lightLeakScene());
  Pass1Settings settings;
  settings.particles = 1'000'000;
  const Pass1Solution s = solvePass1(scene, settings);

  Camera camera;
  camera.position = {3.5f, 1.2f, 2.0f};
  camera.forward = {0, -1, 0};
  camera.up = {0, 0, -1};
  camera.yfov = 1.0f;
  PathTracerSettings pt;
  pt.width = pt.height = 96;
  pt.samplesPerPixel = 64;
  pt.maxDepth = 32;
  const PathRenderResult reference = renderPathTraced(scene, camera, pt, CancelToken{}, {});
  const ImageLayer* beauty = reference.image.findLayer("");
  FirstPassImageSettings image;
  image.width = image.height = pt.width;
  image.samplesPerPixel = 1;
  const RenderedImage smooth = renderFirstPassImage(scene, s, camera, image);
  image.smooth = false;
  const RenderedImage flat = renderFirstPassImage(scene, s, camera, image);

  const PinholeCamera pinhole(camera, pt.width, pt.height);
  // The floor leaf at the foot of the wall (it must be of the minimum area) and the part of
  // it in the lit room.
  const std::optional<Hit> footHit = scene.intersect(Ray{{3.89f, 1.0f, 2.0f}, {0, -1, 0}});
  ASSERT_TRUE(footHit);
  const uint32_t foot = s.leafAt(footHit->triangle, footHit->b1, footHit->b2, true).index();
  EXPECT_LT(s.hierarchy.elements()[foot].area * 0.25f, settings.minAreaFraction * s.hierarchy.totalDiffuseArea());
  float footLo, footHi;
  xRange(s.hierarchy, foot, &footLo, &footHi);
  ASSERT_LT(footLo, kWallX0);
  ASSERT_GT(footHi, kWallX0);
  const double visibleFraction = (kWallX0 - footLo) / (footHi - footLo);
  // Strips [x0, x1) of floor; the last is the part of the foot leaf in the lit room.
  const float strips[5][2] = {{3.0f, 3.3f}, {3.3f, 3.6f}, {3.6f, 3.8f}, {3.8f, footLo}, {footLo, kWallX0}};
  for (const auto& strip : strips) {
    double path = 0, firstSmooth = 0, firstFlat = 0;
    int pixels = 0;
    for (int y = 0; y < pt.height; ++y)
      for (int x = 0; x < pt.width; ++x) {
        const Ray ray = pinhole.generateRay(float(x) + 0.5f, float(y) + 0.5f);
        const std::optional<Hit> hit = scene.intersect(ray);
        if (!hit) continue;
        const Vec3 p = ray.origin + ray.direction * hit->t;
        if (std::fabs(p.y) > 1e-3f || p.x < strip[0] || p.x >= strip[1]) continue;
        const size_t i = (size_t(y) * size_t(pt.width) + size_t(x)) * 4;
        path += luminance(Rgb(beauty->pixels[i], beauty->pixels[i + 1], beauty->pixels[i + 2]));
        const ImageLayer* a = smooth.findLayer("");
        const ImageLayer* b = flat.findLayer("");
        firstSmooth += luminance(Rgb(a->pixels[i], a->pixels[i + 1], a->pixels[i + 2]));
        firstFlat += luminance(Rgb(b->pixels[i], b->pixels[i + 1], b->pixels[i + 2]));
        ++pixels;
      }
    ASSERT_GT(pixels, 40) << strip[0];
    std::printf("strip %.3f..%.3f: %d pixels, path %.4f, smooth %.4f (%.3f), flat %.4f (%.3f)\n", strip[0], strip[1],
                pixels, path / pixels, firstSmooth / pixels, firstSmooth / path, firstFlat / pixels, firstFlat / path);
    if (strip[1] <= footLo) {
      // Up to the last element: the path tracer's level (5%: pass-1 noise at 1M particles is
      // about 1% per strip, the path tracer's 1-2%; before the guards the lit room was 8%
      // dark from light spread into the dark room through clusters).
      EXPECT_NEAR(firstSmooth / path, 1.0, 0.05) << "strip " << strip[0] << ".." << strip[1];
      EXPECT_NEAR(firstFlat / path, 1.0, 0.05) << "strip " << strip[0] << ".." << strip[1];
    } else {
      // The minimum-area element at the foot of the wall, partly under it: its flat value is
      // the received power over its whole area, the visible fraction of the true level. That
      // band (one minimum-area element, 3 cm here) is the resolution limit, not a coarse
      // element's width.
      EXPECT_NEAR(firstFlat / path, visibleFraction, 0.08) << "strip " << strip[0] << ".." << strip[1];
    }
  }
}

TEST(LightLeak, OneAndTwoThreadsGiveTheSameBits) {
  const RenderScene scene(lightLeakScene());
  Pass1Settings settings;
  settings.particles = 200'000;
  settings.particlesPerIteration = 25'000;
  const Pass1Solution one = pass1test::solveWithThreads(scene, settings, 1),
                      two = pass1test::solveWithThreads(scene, settings, 2);
  ASSERT_EQ(one.hierarchy.elements().size(), two.hierarchy.elements().size());
  for (size_t e = 0; e < one.hierarchy.elements().size(); ++e)
    ASSERT_EQ(one.hierarchy.elements()[e].occluderState, two.hierarchy.elements()[e].occluderState);
  for (uint32_t c = 0; c < one.hierarchy.clusters().size(); ++c)
    ASSERT_EQ(one.hierarchy.clusterMayReceive(c), two.hierarchy.clusterMayReceive(c));
  EXPECT_EQ(one.statistics.rays, two.statistics.rays);
  EXPECT_EQ(0, std::memcmp(one.radiosity.data(), two.radiosity.data(), one.radiosity.size() * sizeof(Rgb)));
}

// The cost: on the Cornell box the guard refines only along the blocks' footprints. Every
// crossed floor element touches a footprint (the blocks stand there); leaves stay bounded.
TEST(LightLeak, CornellBoxRefinesOnlyAlongTheBlockFootprints) {
  const SceneDescription description = pass1test::cornellBox(true);
  const RenderScene scene{SceneDescription(description)};
  Pass1Settings settings;
  settings.particles = 400'000;
  const Pass1Solution s = solvePass1(scene, settings);
  const ElementHierarchy& h = s.hierarchy;
  const uint32_t floorPatch = h.patchOfTriangle(description.objects[pass1test::objectNamed(description, "floor")].firstTriangle);
  // The blocks' footprints as (x, z) bounds (mm, pass1_test_scenes.h), widened by a hair.
  const float boxes[2][4] = {{0.082f, 0.290f, 0.065f, 0.272f}, {0.265f, 0.472f, 0.247f, 0.456f}};
  size_t crossedFloor = 0, tested = 0;
  for (uint32_t e = 0; e < h.elements().size(); ++e) {
    const SurfaceElement& element = h.elements()[e];
    tested += element.occluderState != kOccluderUntested;
    if (element.patch != floorPatch || element.occluderState != kOccluderCrossed) continue;
    ++crossedFloor;
    Vec3 corners[4];
    const int n = h.elementCorners(e, corners);
    float x0 = kInfinity, x1 = -kInfinity, z0 = kInfinity, z1 = -kInfinity;
    for (int k = 0; k < n; ++k)
      x0 = std::min(x0, corners[k].x), x1 = std::max(x1, corners[k].x), z0 = std::min(z0, corners[k].z),
      z1 = std::max(z1, corners[k].z);
    bool touches = false;
    for (const auto& b : boxes) touches |= x0 <= b[1] && x1 >= b[0] && z0 <= b[3] && z1 >= b[2];
    EXPECT_TRUE(touches) << "crossed floor element " << e << " away from both blocks";
  }
  EXPECT_GT(crossedFloor, 0u);
  // Before the guards this solve made 23992 elements, 18003 leaves; with them 25181, 18892
  // (+5%): refinement follows the footprints' perimeter, not the floor's area.
  EXPECT_LT(s.leafCount(), 20000u);
  std::printf("cornell 400k: elements %zu, leaves %zu, tested %zu, crossed floor %zu, rays %llu\n",
              h.elements().size(), s.leafCount(), tested, crossedFloor, (unsigned long long)s.statistics.rays);
}

}  // namespace
}  // namespace twopass
