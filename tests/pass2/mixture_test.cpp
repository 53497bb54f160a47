// The gather mixture: its pdf integrates over the sphere of directions to what its sampler
// produces, and the source region test follows the element and cluster trees.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/rng.h"
#include "materials/bsdf.h"
#include "core/sampling.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/gather_tracer.h"
#include "pass2_gather/mixture_learning.h"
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
  static void expectPdfIntegratesToWhatTheSamplerProduces(bool adaptive);
  static RenderScene* scene_;
  static Pass1Solution* solution_;
};
RenderScene* Pass2Mixture::scene_ = nullptr;
Pass1Solution* Pass2Mixture::solution_ = nullptr;

// Integral of the mixture pdf over the sphere (stratified directions, sum pdf 4 pi / N)
// against share + (1 - share) * (share of link samples whose point is the first hit), the
// latter from the sampler itself: the two computations share only the region test. With a
// fixed share (alpha) and with each point's adaptive one.
TEST_F(Pass2Mixture, PdfIntegratesOverTheSphereToWhatTheSamplerProduces) {
  expectPdfIntegratesToWhatTheSamplerProduces(false);
}

TEST_F(Pass2Mixture, AdaptiveSharePdfIntegratesOverTheSphereToWhatTheSamplerProduces) {
  expectPdfIntegratesToWhatTheSamplerProduces(true);
}

void Pass2Mixture::expectPdfIntegratesToWhatTheSamplerProduces(bool adaptive) {
  GatherMixture mixture(*solution_);
  if (adaptive) learnGatherShares(*scene_, mixture);
  const LightSampler lights(*scene_);
  const PinholeCamera camera(pass2test::kCornellCamera, 8, 8);
  Pass2Settings settings;
  settings.alpha = 0.3f;
  settings.adaptiveShare = adaptive;
  const GatherTracer tracer(*scene_, lights, mixture, camera, settings);
  const Vec3 centre(0.278f, 0.274f, 0.28f);
  const Vec3 targets[] = {{0.278f, 0.0f, 0.28f}, {0.30f, 0.30f, 0.559f}, {0.02f, 0.0f, 0.54f}, {0.0f, 0.5f, 0.03f}};
  for (const Vec3& target : targets) {
    const GatherPoint g = gatherPointSeen(*scene_, *solution_, centre, target);
    GatherSources sources;
    mixture.sourcesAt(g.leaf, sources);
    size_t entryCount = 0;
    for (int r = 0; r < sources.count; ++r) entryCount += sources.receivers[size_t(r)].count;
    ASSERT_GE(entryCount, 20u) << "a point with many links";
    const Material& material = scene_->description().materials[g.point.material];
    const Bsdf bsdf(material.kind, scene_->baseColor(g.point), material.ior, g.point.shadingNormal, g.point.geometricNormal);

    // The sampler: share of link samples that reach their point.
    const int linkSamples = 100'000;
    int visible = 0;
    RandomStream rng(5, 0, 0);
    for (int i = 0; i < linkSamples; ++i) {
      const MixtureEntry& m = mixture.pick(sources, rng.next1D());
      Vec3 y;
      ElementId sampledLeaf;
      ASSERT_TRUE(mixture.samplePoint(m.source, rng.next1D(), rng.next2D(), &y, &sampledLeaf));
      const Vec3 direction = normalize(y - g.point.position);
      const Ray ray{scene_->spawnRayOrigin(g.point, direction), direction};
      Hit hit;
      SurfacePoint p;
      const ElementId leaf = firstHitLeaf(*scene_, *solution_, ray, &hit, &p);
      const float expected = length(y - ray.origin);
      visible += leaf.valid() && std::fabs(hit.t - expected) <= 1e-3f * expected + 1e-6f && leaf == sampledLeaf;
      EXPECT_TRUE(mixture.contains(m.source, sampledLeaf));
    }
    const double acceptance = double(visible) / linkSamples;
    EXPECT_GT(acceptance, 0.5);  // the test means something only if most link samples count
    const double share = GatherMixture::bsdfShare(sources, settings.alpha, adaptive);
    if (adaptive) {
      EXPECT_GE(share, MixtureLearning::kMinShare - 0.01);
    }
    EXPECT_LE(share, 1.0);
    const double expectedIntegral = share + (1.0 - share) * acceptance;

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
        const float pdf = tracer.gatherPdf(sources, bsdf.pdf(g.wo, direction), leaf, hit.t,
                                           std::fabs(dot(p.geometricNormal, direction)));
        if (std::isfinite(pdf)) integral += pdf;
      }
    integral *= 4.0 * kPi / (double(nCos) * nPhi);
    // Stratified integration and 1e5 Bernoulli samples: both errors are ~0.1-0.2%; measured
    // differences 0.0000-0.0014 at the four points.
    std::printf("mixture pdf integral %.4f, expected %.4f (share %.3f, acceptance %.4f, %zu entries)\n", integral,
                expectedIntegral, share, acceptance, entryCount);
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
  // Every entry is a surface element or cluster; per receiver and over the receivers of the
  // chain, probabilities sum to 1 and the cdf ends at 1.
  GatherSources sources;
  mixture.sourcesAt(g.leaf, sources);
  ASSERT_GE(sources.count, 2);
  double receiverSum = 0;
  for (int r = 0; r < sources.count; ++r) receiverSum += sources.receivers[size_t(r)].probability;
  EXPECT_NEAR(receiverSum, 1.0, 1e-5);
  EXPECT_EQ(sources.receivers[size_t(sources.count - 1)].cdf, 1.0f);
  int receiversWithEntries = 0;
  for (ElementId id = g.leaf; id.valid(); id = solution_->parentOf(id)) {
    const std::span<const MixtureEntry> entries = mixture.entriesOf(id);
    if (entries.empty()) continue;
    ++receiversWithEntries;
    double sum = 0;
    for (const MixtureEntry& m : entries) {
      EXPECT_TRUE(m.source.kind() == ElementKind::Surface || m.source.kind() == ElementKind::Cluster);
      EXPECT_TRUE(m.regionBegin < m.regionEnd);
      sum += m.probability;
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
    EXPECT_EQ(entries.back().cdf, 1.0f);
  }
  EXPECT_EQ(receiversWithEntries, sources.count);
}

// The mixture's own leaf lookup (a compact copy of the child links) must name the same leaf
// as the solution's at every point, both sides, or the link pdf would read the wrong region.
TEST_F(Pass2Mixture, LeafLookupMatchesTheSolutions) {
  const GatherMixture mixture(*solution_);
  const uint32_t triangles = uint32_t(scene_->description().geometry.indices.size() / 3);
  RandomStream random(5, 0, 0);
  size_t valid = 0;
  std::vector<uint8_t> seen(solution_->hierarchy.elements().size(), 0);
  for (uint32_t t = 0; t < triangles; ++t)
    for (int k = 0; k < 400; ++k) {
      float b1 = random.next1D(), b2 = random.next1D();
      if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
      for (const bool front : {true, false}) {
        const ElementId expected = solution_->leafAt(t, b1, b2, front);
        ASSERT_EQ(mixture.leafAt(t, b1, b2, front), expected) << "triangle " << t << " (" << b1 << ", " << b2 << ")";
        if (expected.valid()) {
          ++valid;
          seen[expected.index()] = 1;
        }
      }
    }
  size_t leavesSeen = 0;
  for (const uint8_t s : seen) leavesSeen += s;
  EXPECT_GT(valid, size_t(triangles) * 200);  // the diffuse triangles' front sides at least
  EXPECT_GT(leavesSeen, size_t(100));         // refined trees, not just roots
}

// Smooth gather reads are scaled per patch side so that the interpolation, which averages a
// leaf's corner values over the leaf, integrates to the flat values' energy on every tree.
TEST_F(Pass2Mixture, ScaledSmoothReadsKeepEachPatchSidesEnergy) {
  GatherMixture mixture(*solution_);
  mixture.buildCornerValues();
  const CornerValues& scaledCorners = *mixture.cornerValues();
  const CornerValues unscaledCorners = solution_->computeCornerValues();
  const ElementHierarchy& h = solution_->hierarchy;
  const size_t count = h.elements().size();
  std::vector<uint32_t> root(count);
  std::vector<Vec3> flat(count, Vec3(0.0f)), scaled(count, Vec3(0.0f)), unscaled(count, Vec3(0.0f));
  auto cornerMean = [&](const CornerValues& corners, uint32_t e, int n) {
    Vec3 mean(0.0f);
    for (int k = 0; k < n; ++k) mean += corners.radiosity[corners.offset[e] + uint32_t(k)] / float(n);
    return mean;
  };
  for (uint32_t e = 0; e < count; ++e) {
    const SurfaceElement& element = h.elements()[e];
    root[e] = element.parent == kNoIndex ? e : root[element.parent];
    if (!element.isLeaf() || scaledCorners.offset[e] == kNoIndex) continue;
    const int n = h.patches()[element.patch].isQuad ? 4 : 3;
    flat[root[e]] += solution_->reflectedRadiosityOf(ElementId::make(ElementKind::Surface, e)) * element.area;
    scaled[root[e]] += cornerMean(scaledCorners, e, n) * element.area;
    unscaled[root[e]] += cornerMean(unscaledCorners, e, n) * element.area;
  }
  int trees = 0, differing = 0;
  for (uint32_t e = 0; e < count; ++e) {
    if (root[e] != e || !(flat[e].x > 0)) continue;
    ++trees;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(scaled[e][c], flat[e][c], 1e-4 * flat[e][c]) << "tree " << e;
    differing += std::fabs(unscaled[e].x / flat[e].x - 1.0f) > 1e-3f;
  }
  EXPECT_GE(trees, 5);
  EXPECT_GE(differing, 1);  // the interpolation alone does not keep the energy: the scale matters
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
  size_t entries = 0;
  for (uint32_t e = 0; e < elements.size(); ++e)
    for (const MixtureEntry& m : mixture.entriesOf(ElementId::make(ElementKind::Surface, e))) {
      ++entries;
      if (m.source.kind() == ElementKind::Surface) {
        EXPECT_NE(elements[m.source.index()].patch, lampPatch) << "probability " << m.probability;
      }
    }
  EXPECT_GT(entries, 100u);
}

// The link pdf's area density stops scanning a receiver's entries at the first region that
// begins after the hit (they are sorted by region): it must equal the plain sum over every
// entry of the chain whose source contains the hit, for gathering points and hits all over
// the box, both sides. The compact record values must be the solution's.
TEST_F(Pass2Mixture, LinkDensityEqualsTheSumOverEveryEntryOfTheChain) {
  const GatherMixture mixture(*solution_);
  const auto& elements = solution_->hierarchy.elements();
  std::vector<ElementId> leaves;
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].isLeaf() && solution_->hierarchy.patches()[elements[e].patch].diffuse)
      leaves.push_back(ElementId::make(ElementKind::Surface, e));
  ASSERT_GT(leaves.size(), 500u);
  size_t checked = 0, nonZero = 0;
  GatherSources sources;
  for (size_t i = 0; i < leaves.size(); i += 7) {
    mixture.sourcesAt(leaves[i], sources);
    for (int r = 0; r < sources.count; ++r) {
      const std::span<const MixtureEntry> entries = mixture.entriesOf(sources.receivers[size_t(r)]);
      for (size_t k = 1; k < entries.size(); ++k) ASSERT_LE(entries[k - 1].regionBegin, entries[k].regionBegin);
    }
    for (size_t j = 0; j < leaves.size(); j += 5) {
      const ElementId hit = leaves[j];
      const float radiosity = luminance(solution_->reflectedRadiosityOf(hit));
      double expected = 0;
      for (int r = 0; r < sources.count; ++r) {
        double sum = 0;
        for (const MixtureEntry& m : mixture.entriesOf(sources.receivers[size_t(r)]))
          if (mixture.contains(m.source, hit)) sum += double(m.probability) * (m.inversePower * radiosity + m.inverseArea);
        expected += sources.receivers[size_t(r)].probability * sum;
      }
      const float density = mixture.areaDensityAt(sources, hit);
      ASSERT_NEAR(density, expected, 1e-4 * expected + 1e-12) << "gathering leaf " << i << ", hit leaf " << j;
      ++checked;
      if (expected > 0) ++nonZero;
    }
    const ElementId leaf = leaves[i];
    EXPECT_EQ(mixture.radiosityOf(leaf), solution_->radiosityOf(leaf));
    EXPECT_EQ(mixture.areaOf(leaf), solution_->sourceArea(leaf));
    EXPECT_TRUE(mixture.onDiffusePatch(leaf));
  }
  EXPECT_GT(nonZero, checked / 10) << "of " << checked;
}

// Points of a source are drawn in proportion to pass 1's reflected radiosity: over many
// samples of the largest cluster and of a refined patch, each leaf's share of the samples
// matches B_r(leaf) A(leaf) / Phi_r(source), and the area density the pdf uses at a leaf
// integrates (sum of density x area over the leaves) to 1.
TEST_F(Pass2Mixture, SourcePointsFollowTheReflectedPower) {
  const GatherMixture mixture(*solution_);
  const ElementHierarchy& h = solution_->hierarchy;
  // The top cluster, and the most refined patch root.
  ElementId cluster;
  for (uint32_t c = 0; c < h.clusters().size(); ++c)
    if (h.clusters()[c].parent == kNoIndex) cluster = ElementId::make(ElementKind::Cluster, c);
  uint32_t bestPatch = 0;
  std::vector<int> leavesPerPatch(h.patches().size(), 0);
  for (const SurfaceElement& e : h.elements())
    if (e.isLeaf() && !e.backSide) ++leavesPerPatch[e.patch];
  for (uint32_t p = 0; p < h.patches().size(); ++p)
    if (leavesPerPatch[p] > leavesPerPatch[bestPatch]) bestPatch = p;
  ASSERT_GE(leavesPerPatch[bestPatch], 64);
  for (const ElementId source : {cluster, ElementId::make(ElementKind::Surface, bestPatch)}) {
    ASSERT_TRUE(source.valid());
    const double power = mixture.reflectedPower(source);
    ASSERT_GT(power, 0.0);
    // Expected share per leaf, and the density integral.
    std::vector<double> expected(h.elements().size(), 0.0);
    double densityIntegral = 0;
    for (uint32_t e = 0; e < h.elements().size(); ++e) {
      const ElementId leaf = ElementId::make(ElementKind::Surface, e);
      if (!h.elements()[e].isLeaf() || !mixture.contains(source, leaf)) continue;
      expected[e] = mixture.reflectedPower(leaf) / power;
      densityIntegral += mixture.reflectedPower(leaf) / power;  // B_r / Phi_r(S) x A
    }
    EXPECT_NEAR(densityIntegral, 1.0, 1e-4);
    const int samples = 400'000;
    std::vector<int> counts(h.elements().size(), 0);
    RandomStream rng(11, source.bits, 0);
    for (int i = 0; i < samples; ++i) {
      Vec3 y;
      ElementId sampledLeaf;
      ASSERT_TRUE(mixture.samplePoint(source, rng.next1D(), rng.next2D(), &y, &sampledLeaf));
      // The point lies in the leaf the sampler names (its patch plane, inside the leaf's
      // parameter range), and that leaf belongs to the source.
      ASSERT_TRUE(sampledLeaf.valid() && sampledLeaf.kind() == ElementKind::Surface);
      const uint32_t leaf = sampledLeaf.index();
      ASSERT_GT(expected[leaf], 0.0) << "sample " << i << " in a leaf outside the source or without light";
      const SurfaceElement& element = h.elements()[leaf];
      const Patch& patch = h.patches()[element.patch];
      ASSERT_LT(std::fabs(dot(y - patch.origin, patch.normal)), 1e-5f);
      const Vec3 d = y - patch.origin;
      const float e11 = dot(patch.edge1, patch.edge1), e12 = dot(patch.edge1, patch.edge2), e22 = dot(patch.edge2, patch.edge2);
      const float r1 = dot(d, patch.edge1), r2 = dot(d, patch.edge2), det = e11 * e22 - e12 * e12;
      const Vec2 uv{(e22 * r1 - e12 * r2) / det, (e11 * r2 - e12 * r1) / det};
      // uv = o + s e1 + t e2 in the patch's parameters.
      const Vec2 q = uv - element.o;
      const float elementDet = element.e1.x * element.e2.y - element.e1.y * element.e2.x;
      const Vec2 st{(q.x * element.e2.y - q.y * element.e2.x) / elementDet,
                    (element.e1.x * q.y - element.e1.y * q.x) / elementDet};
      const float tol = 1e-3f;
      ASSERT_TRUE(st.x >= -tol && st.y >= -tol && (patch.isQuad ? st.x <= 1 + tol && st.y <= 1 + tol : st.x + st.y <= 1 + tol))
          << "sample " << i << " at (" << st.x << ", " << st.y << ") of its leaf";
      ++counts[leaf];
    }
    // Chi-square over leaves with >= 20 expected samples (the rest pooled).
    double chi2 = 0, pooledExpected = 0, pooledCount = 0;
    int bins = 0;
    for (size_t e = 0; e < expected.size(); ++e) {
      if (expected[e] == 0.0) continue;
      const double want = expected[e] * samples;
      if (want < 20) {
        pooledExpected += want;
        pooledCount += counts[e];
        continue;
      }
      chi2 += (counts[e] - want) * (counts[e] - want) / want;
      ++bins;
    }
    if (pooledExpected > 0) {
      chi2 += (pooledCount - pooledExpected) * (pooledCount - pooledExpected) / pooledExpected;
      ++bins;
    }
    // For k bins the statistic has mean k - 1 and sd sqrt(2 (k - 1)): allow 5 sd.
    const double dof = bins - 1;
    std::printf("source %s: %d bins, chi2 %.1f (dof %.0f)\n", source.kind() == ElementKind::Cluster ? "cluster" : "patch",
                bins, chi2, dof);
    EXPECT_GT(bins, 30);
    EXPECT_LT(chi2, dof + 5 * std::sqrt(2 * dof));
  }
}

}  // namespace
}  // namespace twopass
