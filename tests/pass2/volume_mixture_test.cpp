// The gather mixture at points in media (volume_mixture.h): link samples from a point in a
// fog-filled room follow the link pdf (chi-square over bins of directions), the pdf
// integrates to the share of samples that count, the surface tables do not see the media,
// and volume receivers hold no emitters and only finite, positive probabilities.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/rng.h"
#include "core/sampling.h"
#include "media/homogeneous_medium.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/volume_learning.h"
#include "pass2_test_util.h"

namespace twopass {
namespace {

// A closed 2 m room of albedo 0.6 with a block standing in it (hidden points), a black
// emitting lamp under the ceiling (a pure emitter), a point light, and fog filling it.
SceneDescription foggyRoom() {
  SceneDescription d;
  addBox(d, {0, 0, 0}, {2, 2, 2}, addMaterial(d, pass1test::diffuse(Rgb(0.6f))), true, "room");
  addBox(d, {1.1f, 0, 0.6f}, {1.6f, 1.2f, 1.1f}, addMaterial(d, pass1test::diffuse(Rgb(0.5f, 0.6f, 0.7f))), false,
         "block");
  addQuad(d, {0.3f, 1.99f, 0.3f}, {0.8f, 1.99f, 0.3f}, {0.8f, 1.99f, 0.8f}, {0.3f, 1.99f, 0.8f},
          addMaterial(d, pass1test::diffuse(Rgb(0.0f), Rgb(8.0f))), "lamp");
  PunctualLight light;
  light.position = {1.5f, 1.7f, 1.6f};
  light.intensity = Rgb(1.0f);
  d.lights.push_back(light);
  d.media.push_back(test::homogeneous("fog", Rgb(0.05f), Rgb(0.6f), 0.3f));
  d.sceneMedium = 0;
  return d;
}

struct FirstHit {
  ElementId target;  // GatherMixture::targetAt; invalid on a miss
  float distance = 0, absCos = 0;
};

FirstHit firstHit(const RenderScene& scene, const GatherMixture& mixture, Vec3 x, Vec3 direction) {
  FirstHit out;
  const std::optional<Hit> hit = scene.intersect(Ray{x, direction});
  if (!hit) return out;
  const Vec3 n = scene.triangleNormal(hit->triangle);
  out.target = mixture.targetAt(hit->triangle, hit->b1, hit->b2, dot(direction, n) < 0.0f);
  out.distance = hit->t;
  out.absCos = std::fabs(dot(n, direction));
  return out;
}

class VolumeMixtureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new RenderScene(foggyRoom());
    // Coarse elements (at least 0.2% of the area, boxes of 0.2%^1.5 of the room): the quadrature
    // of the chi-square test must resolve the smallest source from the point.
    Pass1Settings settings;
    settings.particles = 120'000;
    settings.seed = 3;
    settings.minAreaFraction = 2e-3f;
    solution_ = new Pass1Solution(solvePass1(*scene_, settings));
    mixture_ = new GatherMixture(*solution_);
  }
  static void TearDownTestSuite() {
    delete mixture_;
    delete solution_;
    delete scene_;
  }
  // The chain at x, checked to hold both kinds of sources.
  static VolumeSources sourcesAt(Vec3 x) {
    VolumeSources sources;
    mixture_->volumeSourcesAt(mixture_->volumeLeafAt(0, x), sources);
    size_t surfaceEntries = 0, volumeEntries = 0;
    for (int r = 0; r < sources.count; ++r) {
      surfaceEntries += sources.receivers[size_t(r)].surfaceCount;
      volumeEntries += sources.receivers[size_t(r)].volumeCount;
    }
    EXPECT_GE(surfaceEntries, 3u);
    EXPECT_GE(volumeEntries, 3u);
    return sources;
  }
  // Share of link samples from x that count (their point is not hidden).
  static double acceptance(const VolumeSources& sources, Vec3 x, int samples) {
    RandomStream rng(11, 0, 0);
    int counted = 0;
    for (int i = 0; i < samples; ++i) {
      VolumeLinkSample s;
      if (!mixture_->volumeMixture().sampleLink(*mixture_, sources, x, rng.next1D(), rng.next1D(), rng.next2D(), &s))
        continue;
      const FirstHit hit = firstHit(*scene_, *mixture_, x, s.direction);
      counted += s.countsWith(hit.target, hit.distance);
    }
    return double(counted) / samples;
  }
  static RenderScene* scene_;
  static Pass1Solution* solution_;
  static GatherMixture* mixture_;
};
RenderScene* VolumeMixtureTest::scene_ = nullptr;
Pass1Solution* VolumeMixtureTest::solution_ = nullptr;
GatherMixture* VolumeMixtureTest::mixture_ = nullptr;

// On octree planes (x = 0.6 is not, y = 1 and z = 1.5 are), beside the block, in a corner.
const Vec3 kPoints[] = {{0.6f, 1.0f, 1.5f}, {1.35f, 0.5f, 1.35f}, {0.4f, 0.4f, 0.4f}};

// Bins of equal solid angle (cos theta x phi); the expected count of a bin is the number of
// samples times the link pdf integrated over it (24 x 24 jittered directions per bin, each
// traced to its first hit); the counted samples are binned by direction.
TEST_F(VolumeMixtureTest, LinkSamplesFollowTheLinkPdf) {
  constexpr int kCos = 24, kPhi = 48, kSub = 24, kSamples = 100'000;
  for (const Vec3& x : kPoints) {
    const VolumeSources sources = sourcesAt(x);
    auto binOf = [&](Vec3 d) {
      const int i = std::clamp(int((1.0f - d.z) * 0.5f * kCos), 0, kCos - 1);
      float phi = std::atan2(d.y, d.x);
      if (phi < 0) phi += 2 * kPi;
      const int j = std::clamp(int(phi / (2 * kPi) * kPhi), 0, kPhi - 1);
      return i * kPhi + j;
    };
    std::vector<double> expected(kCos * kPhi, 0.0), counts(kCos * kPhi, 0.0);
    const double cell = 4.0 * kPi / (double(kCos) * kPhi * kSub * kSub);
    RandomStream jitter(14, 0, 0);
    for (int i = 0; i < kCos * kSub; ++i)
      for (int j = 0; j < kPhi * kSub; ++j) {
        const Vec2 u = jitter.next2D();
        const Vec3 d = sampleUniformSphere({(float(i) + u.x) / (kCos * kSub), (float(j) + u.y) / (kPhi * kSub)});
        const FirstHit hit = firstHit(*scene_, *mixture_, x, d);
        const float pdf = mixture_->volumeLinkPdf(sources, x, d, hit.target, hit.distance, hit.absCos);
        if (std::isfinite(pdf)) expected[size_t(binOf(d))] += pdf * cell * kSamples;
      }
    RandomStream rng(12, 0, 0);
    for (int k = 0; k < kSamples; ++k) {
      VolumeLinkSample s;
      if (!mixture_->volumeMixture().sampleLink(*mixture_, sources, x, rng.next1D(), rng.next1D(), rng.next2D(), &s))
        continue;
      const FirstHit hit = firstHit(*scene_, *mixture_, x, s.direction);
      if (s.countsWith(hit.target, hit.distance)) counts[size_t(binOf(s.direction))] += 1;
    }
    // Chi-square over bins expecting >= 20 samples, the rest pooled.
    double chi2 = 0, pooledExpected = 0, pooledCount = 0;
    int bins = 0;
    for (size_t b = 0; b < expected.size(); ++b) {
      if (expected[b] < 20) {
        pooledExpected += expected[b];
        pooledCount += counts[b];
        continue;
      }
      chi2 += (counts[b] - expected[b]) * (counts[b] - expected[b]) / expected[b];
      ++bins;
    }
    if (pooledExpected > 0) {
      chi2 += (pooledCount - pooledExpected) * (pooledCount - pooledExpected) / pooledExpected;
      ++bins;
    }
    const double dof = bins - 1;
    std::printf("point (%.2f, %.2f, %.2f): %d bins, chi2 %.1f (dof %.0f)\n", x.x, x.y, x.z, bins, chi2, dof);
    EXPECT_GT(bins, 200);
    EXPECT_LT(chi2, dof + 5 * std::sqrt(2 * dof));
  }
}

// The link pdf and the whole mixture's (phase share 0.4, Henyey-Greenstein g 0.3) over
// stratified directions, against 1 - (share of hidden link samples) from the sampler; and one
// box's chord density alone integrates to 1 from inside and from outside the box.
TEST_F(VolumeMixtureTest, PdfIntegratesToTheMassOfCountedSamples) {
  const HomogeneousMediumModel fog(scene_->description().media[0]);
  constexpr float kShare = 0.4f;
  constexpr int kCos = 400, kPhi = 800;
  for (const Vec3& x : kPoints) {
    const VolumeSources sources = sourcesAt(x);
    const double counted = acceptance(sources, x, 100'000);
    const Vec3 wo = normalize(Vec3(0.3f, -0.2f, 1.0f));
    double link = 0, mixture = 0, inside = 0, outside = 0;
    RandomStream jitter(13, 0, 0);
    for (int i = 0; i < kCos; ++i)
      for (int j = 0; j < kPhi; ++j) {
        const Vec2 u = jitter.next2D();
        const Vec3 d = sampleUniformSphere({(float(i) + u.x) / kCos, (float(j) + u.y) / kPhi});
        const FirstHit hit = firstHit(*scene_, *mixture_, x, d);
        const float p = mixture_->volumeLinkPdf(sources, x, d, hit.target, hit.distance, hit.absCos);
        const float q =
            mixture_->volumeDirectionPdf(sources, fog, x, wo, d, kShare, hit.target, hit.distance, hit.absCos);
        if (std::isfinite(p)) link += p;
        if (std::isfinite(q)) mixture += q;
        inside += VolumeMixture::chordDensity(x, d, x - Vec3(0.2f, 0.1f, 0.3f), x + Vec3(0.1f, 0.4f, 0.2f), 1 / 0.075f);
        outside += VolumeMixture::chordDensity(x, d, x + Vec3(0.3f, -0.2f, 0.1f), x + Vec3(0.5f, 0.1f, 0.2f), 1 / 0.006f);
      }
    const double scale = 4.0 * kPi / (double(kCos) * kPhi);
    link *= scale;
    mixture *= scale;
    std::printf("point (%.2f, %.2f, %.2f): link pdf %.4f, counted %.4f; mixture %.4f; chords %.4f %.4f\n", x.x, x.y,
                x.z, link, counted, mixture, inside * scale, outside * scale);
    EXPECT_GT(counted, 0.6);
    EXPECT_LT(counted, 0.999);  // some samples hidden: the test sees the rule
    EXPECT_NEAR(link, counted, 0.006);
    EXPECT_NEAR(mixture, kShare + (1 - kShare) * counted, 0.006);
    EXPECT_NEAR(inside * scale, 1.0, 0.003);
    EXPECT_NEAR(outside * scale, 1.0, 0.01);
  }
}

// The surface tables are built from the surface receivers' links alone: the same solution
// without its volume elements and their links gives the same entries and the same bytes,
// and a scene without media has no volume tables at all.
TEST_F(VolumeMixtureTest, SurfaceTablesDoNotSeeTheMedia) {
  Pass1Solution plain = *solution_;
  std::vector<Link>& links = plain.links.mutableAll();
  links.erase(std::remove_if(links.begin(), links.end(),
                             [](const Link& l) {
                               return l.receiver.kind() == ElementKind::Volume || l.source.kind() == ElementKind::Volume;
                             }),
              links.end());
  plain.volumes.mutableElements().clear();
  plain.volumes.mutableRoots().assign(plain.volumes.roots().size(), kNoIndex);
  plain.volumePower.clear();
  const GatherMixture without(plain);
  EXPECT_EQ(without.volumeMixture().bytesUsed(), 0u);
  EXPECT_GT(mixture_->volumeMixture().bytesUsed(), 0u);
  EXPECT_EQ(without.bytesUsed(), mixture_->bytesUsed() - mixture_->volumeMixture().bytesUsed());
  ASSERT_EQ(without.entryCount(), mixture_->entryCount());
  auto sameEntries = [&](ElementId receiver) {
    const auto a = mixture_->entriesOf(receiver), b = without.entriesOf(receiver);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].source, b[k].source);
      EXPECT_EQ(a[k].probability, b[k].probability);
      EXPECT_EQ(a[k].cdf, b[k].cdf);
      EXPECT_EQ(a[k].inversePower, b[k].inversePower);
    }
  };
  for (uint32_t e = 0; e < solution_->hierarchy.elements().size(); ++e)
    sameEntries(ElementId::make(ElementKind::Surface, e));
  for (uint32_t c = 0; c < solution_->hierarchy.clusters().size(); ++c)
    sameEntries(ElementId::make(ElementKind::Cluster, c));

  const RenderScene cornell(pass1test::cornellBox(true));
  const Pass1Solution s = pass2test::solve(cornell, 20'000);
  const GatherMixture m(s);
  EXPECT_EQ(m.volumeMixture().bytesUsed(), 0u);
  EXPECT_EQ(m.volumeMixture().receiverCount(), 0u);
  EXPECT_FALSE(m.volumeLeafAt(0, {0.2f, 0.2f, 0.2f}).valid());
}

// Links from the lamp (a pure emitter) and the point light reach the fog, but no volume
// receiver holds them; every probability is finite and positive, the cdfs end at 1, and the
// chain of a leaf runs up its ancestors.
TEST_F(VolumeMixtureTest, VolumeReceiversHoldNoEmittersAndOnlyPositiveProbabilities) {
  const ElementHierarchy& h = solution_->hierarchy;
  auto isLamp = [&](ElementId id) {
    return id.kind() == ElementKind::Surface && !isBlack(h.patches()[h.elements()[id.index()].patch].frontExitance);
  };
  size_t emitterLinks = 0;
  for (const Link& l : solution_->links.all())
    if (l.receiver.kind() == ElementKind::Volume && (l.source.kind() == ElementKind::Light || isLamp(l.source)))
      ++emitterLinks;
  EXPECT_GT(emitterLinks, 10u);
  const VolumeMixture& volumes = mixture_->volumeMixture();
  EXPECT_GT(volumes.receiverCount(), 10u);
  size_t checked = 0;
  for (uint32_t v = 0; v < solution_->volumes.size(); ++v) {
    const ElementId id = ElementId::make(ElementKind::Volume, v);
    const auto entries = volumes.entriesOf(id);
    double sum = 0;
    for (const VolumeMixtureEntry& e : entries) {
      EXPECT_NE(e.source.kind(), ElementKind::Light);
      if (e.source.kind() == ElementKind::Surface) {
        EXPECT_FALSE(isLamp(e.source));
      }
      EXPECT_TRUE(std::isfinite(e.probability) && e.probability > 0);
      EXPECT_TRUE(isFinite(e.inScattered) && luminance(e.inScattered) > 0);
      sum += e.probability;
    }
    if (!entries.empty()) {
      EXPECT_EQ(entries.back().cdf, 1.0f);
      EXPECT_NEAR(sum, 1.0, 1e-5);
      ++checked;
    }
    const ElementId up = volumes.chainNext(id);
    if (up.valid()) {  // a strict ancestor with entries
      uint32_t a = solution_->volumes.elements()[v].parent;
      while (a != kNoIndex && a != up.index()) a = solution_->volumes.elements()[a].parent;
      EXPECT_EQ(a, up.index());
      EXPECT_FALSE(volumes.entriesOf(up).empty());
    }
  }
  EXPECT_EQ(checked, volumes.receiverCount());
}

// The learned phase shares (volume_learning.h): the same on 1 and 2 threads, within
// [kMinShare, 1], and the sources of every leaf take its head's.
TEST_F(VolumeMixtureTest, LearnedSharesDoNotDependOnTheThreadCount) {
  GatherMixture one(*solution_), two(*solution_);
  tbb::task_arena(1).execute([&] { learnMediumShares(*scene_, one); });
  tbb::task_arena(2).execute([&] { learnMediumShares(*scene_, two); });
  const VolumeMixture::ChainHeads chains = one.volumeMixture().chainHeads();
  ASSERT_GT(chains.heads.size(), 10u);
  size_t below = 0;
  for (size_t i = 0; i < chains.heads.size(); ++i) {
    VolumeSources a, b, leaf;
    one.volumeSourcesAt(chains.heads[i], a);
    two.volumeSourcesAt(chains.heads[i], b);
    EXPECT_EQ(a.adaptiveShare, b.adaptiveShare);
    EXPECT_GE(a.adaptiveShare, VolumeLearning::kMinShare - 0.01f);
    EXPECT_LE(a.adaptiveShare, 1.0f);
    below += a.adaptiveShare < 1.0f;
    one.volumeSourcesAt(ElementId::make(ElementKind::Volume, chains.leaves[chains.firstLeaf[i]]), leaf);
    EXPECT_EQ(leaf.adaptiveShare, a.adaptiveShare);
    EXPECT_EQ(GatherMixture::phaseShare(a, 0.3f, true), a.adaptiveShare);
    EXPECT_EQ(GatherMixture::phaseShare(a, 0.3f, false), 0.3f);
  }
  std::printf("%zu of %zu heads learned a share below 1\n", below, chains.heads.size());
}

}  // namespace
}  // namespace twopass
