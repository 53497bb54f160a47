// The gather mixture: its pdf integrates over the sphere of directions to what its sampler
// produces, and the source region test follows the element and cluster trees.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/rng.h"
#include "materials/bsdf.h"
#include "materials/sampling.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/gather_tracer.h"
#include "pass2_test_util.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {
namespace {

struct GatherPoint {
  SurfacePoint point;
  ElementId leaf;
  Vec3 wo;
};

// The surface point the ray from `from` towards `to` hits first.
GatherPoint gatherPointSeen(const RenderScene& scene, const Pass1Solution& solution, Vec3 from, Vec3 to) {
  const Ray ray{from, normalize(to - from)};
  const std::optional<Hit> hit = scene.intersect(ray);
  EXPECT_TRUE(hit.has_value());
  GatherPoint g;
  g.point = scene.surfacePoint(ray, *hit);
  g.leaf = solution.leafAt(g.point.triangle, hit->b1, hit->b2, g.point.frontFace);
  g.wo = -ray.direction;
  return g;
}

// The first-hit leaf (on the side facing the ray) of a ray, invalid on a miss.
ElementId firstHitLeaf(const RenderScene& scene, const Pass1Solution& solution, const Ray& ray, Hit* hitOut,
                       SurfacePoint* pointOut) {
  const std::optional<Hit> hit = scene.intersect(ray);
  if (!hit) return {};
  *hitOut = *hit;
  *pointOut = scene.surfacePoint(ray, *hit);
  return solution.leafAt(pointOut->triangle, hit->b1, hit->b2, pointOut->frontFace);
}

class Pass2Mixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new RenderScene(pass1test::cornellBox(false));
    solution_ = new Pass1Solution(pass2test::solve(*scene_, 300'000));
  }
  static void TearDownTestSuite() {
    delete solution_;
    delete scene_;
  }
  static RenderScene* scene_;
  static Pass1Solution* solution_;
};
RenderScene* Pass2Mixture::scene_ = nullptr;
Pass1Solution* Pass2Mixture::solution_ = nullptr;

// Integral of the mixture pdf over the sphere (stratified directions, sum pdf 4 pi / N)
// against alpha + (1 - alpha) * (share of link samples whose point is the first hit), the
// latter from the sampler itself: the two computations share only the region test.
TEST_F(Pass2Mixture, PdfIntegratesOverTheSphereToWhatTheSamplerProduces) {
  const GatherMixture mixture(*solution_);
  const LightSampler lights(*scene_);
  const PinholeCamera camera(pass2test::kCornellCamera, 8, 8);
  Pass2Settings settings;
  settings.alpha = 0.3f;
  const GatherTracer tracer(*scene_, lights, mixture, camera, settings);
  const Vec3 centre(0.278f, 0.274f, 0.28f);
  const Vec3 targets[] = {{0.278f, 0.0f, 0.28f}, {0.30f, 0.30f, 0.559f}, {0.02f, 0.0f, 0.54f}, {0.0f, 0.5f, 0.03f}};
  for (const Vec3& target : targets) {
    const GatherPoint g = gatherPointSeen(*scene_, *solution_, centre, target);
    const std::span<const MixtureEntry> entries = mixture.entriesOf(g.leaf);
    ASSERT_GE(entries.size(), 20u) << "a point with many links";
    const Material& material = scene_->description().materials[g.point.material];
    const Bsdf bsdf(material.kind, scene_->baseColor(g.point), material.ior, g.point.shadingNormal, g.point.geometricNormal);

    // The sampler: share of link samples that reach their point.
    const int linkSamples = 100'000;
    int visible = 0;
    RandomStream rng(5, 0, 0);
    for (int i = 0; i < linkSamples; ++i) {
      const MixtureEntry& m = GatherMixture::pick(entries, rng.next1D());
      const Vec3 y = solution_->sampleSourcePoint(m.source, rng.next2D(), nullptr, nullptr);
      const Vec3 direction = normalize(y - g.point.position);
      const Ray ray{scene_->spawnRayOrigin(g.point, direction), direction};
      Hit hit;
      SurfacePoint p;
      const ElementId leaf = firstHitLeaf(*scene_, *solution_, ray, &hit, &p);
      const float expected = length(y - ray.origin);
      visible += leaf.valid() && std::fabs(hit.t - expected) <= 1e-3f * expected + 1e-6f && mixture.contains(m.source, leaf);
    }
    const double acceptance = double(visible) / linkSamples;
    EXPECT_GT(acceptance, 0.5);  // the test means something only if most link samples count
    const double expectedIntegral = settings.alpha + (1.0 - settings.alpha) * acceptance;

    // The pdf, integrated over stratified uniform directions.
    const int nCos = 500, nPhi = 1000;
    double integral = 0;
    RandomStream jitter(6, 0, 0);
    for (int i = 0; i < nCos; ++i)
      for (int j = 0; j < nPhi; ++j) {
        const Vec2 u = jitter.next2D();
        const Vec3 direction = sampleUniformSphere({(float(i) + u.x) / nCos, (float(j) + u.y) / nPhi});
        const Ray ray{scene_->spawnRayOrigin(g.point, direction), direction};
        Hit hit;
        SurfacePoint p;
        const ElementId leaf = firstHitLeaf(*scene_, *solution_, ray, &hit, &p);
        const float pdf = tracer.gatherPdf(entries, bsdf.pdf(g.wo, direction), leaf, hit.t,
                                           std::fabs(dot(p.geometricNormal, direction)));
        if (std::isfinite(pdf)) integral += pdf;
      }
    integral *= 4.0 * kPi / (double(nCos) * nPhi);
    // Stratified integration and 1e5 Bernoulli samples: both errors are ~0.1-0.2%; measured
    // differences 0.0000-0.0014 at the four points.
    std::printf("mixture pdf integral %.4f, expected %.4f (acceptance %.4f, %zu entries)\n", integral, expectedIntegral, acceptance, entries.size());
    EXPECT_NEAR(integral, expectedIntegral, 0.005) << "acceptance " << acceptance << ", target (" << target.x << ", "
                                                   << target.y << ", " << target.z << ")";
  }
}

TEST_F(Pass2Mixture, RegionsFollowTheTreesAndTheSide) {
  const GatherMixture mixture(*solution_);
  const GatherPoint g = gatherPointSeen(*scene_, *solution_, {0.278f, 0.274f, 0.28f}, {0.278f, 0.0f, 0.28f});
  ASSERT_TRUE(g.leaf.valid());
  // A leaf is in itself and in every ancestor up to the top cluster.
  int ancestors = 0;
  for (ElementId id = g.leaf; id.valid(); id = solution_->parentOf(id), ++ancestors)
    EXPECT_TRUE(mixture.contains(id, g.leaf));
  EXPECT_GE(ancestors, 2);
  // Not in another patch's root (the back wall seen from the centre).
  const GatherPoint back = gatherPointSeen(*scene_, *solution_, {0.278f, 0.274f, 0.28f}, {0.278f, 0.274f, 0.6f});
  const uint32_t backPatch = solution_->hierarchy.elements()[back.leaf.index()].patch;
  EXPECT_FALSE(mixture.contains(ElementId::make(ElementKind::Surface, backPatch), g.leaf));
  // Every entry is a surface element or cluster, probabilities sum to 1 and the cdf ends at 1.
  const std::span<const MixtureEntry> entries = mixture.entriesOf(g.leaf);
  double sum = 0;
  for (const MixtureEntry& m : entries) {
    EXPECT_TRUE(m.source.kind() == ElementKind::Surface || m.source.kind() == ElementKind::Cluster);
    sum += m.probability;
  }
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_EQ(entries.back().cdf, 1.0f);
}

// The lamp has albedo 0 here: all its link power is emission (NEE's), so no leaf gets a
// lamp element as a source.
TEST_F(Pass2Mixture, PureEmittersAreNoGatherSources) {
  const GatherMixture mixture(*solution_);
  const SceneDescription& d = scene_->description();
  const uint32_t lampPatch =
      solution_->hierarchy.patchOfTriangle(d.objects[pass1test::objectNamed(d, "light")].firstTriangle);
  size_t lampLinks = 0;
  for (const Link& l : solution_->links.all())
    if (l.source.kind() == ElementKind::Surface && solution_->hierarchy.elements()[l.source.index()].patch == lampPatch)
      ++lampLinks;
  ASSERT_GT(lampLinks, 0u);  // pass 1 did record them
  const auto& elements = solution_->hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e)
    for (const MixtureEntry& m : mixture.entriesOf(ElementId::make(ElementKind::Surface, e)))
      if (m.source.kind() == ElementKind::Surface) {
        EXPECT_NE(elements[m.source.index()].patch, lampPatch) << "probability " << m.probability;
      }
}

}  // namespace
}  // namespace twopass
