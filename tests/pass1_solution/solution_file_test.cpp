// The pass-1 solution file: a round trip keeps every bit; other scenes, truncation,
// corruption and other versions are rejected with InputError.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <limits>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass1_solution/solution_file.h"
#include "../pass1/pass1_test_scenes.h"
#include "../path_tracer/test_scenes.h"

namespace twopass {
namespace {

// One set of files per test process: ctest runs each test of the suite as its own process, in
// parallel, and each process writes the suite's solution again.
std::filesystem::path temporaryFile(const std::string& name) {
  return std::filesystem::path(TWOPASS_BINARY_DIR) /
         ("pass1_test_" + name + "_" + std::to_string(long(getpid())) + ".p1");
}

std::vector<char> readBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::filesystem::path& file, const std::vector<char>& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

class Pass1SolutionFile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new RenderScene(pass1test::cornellBox(true));
    Pass1Settings settings;
    settings.particles = 150'000;
    // Values other than the defaults, so that a setting the file dropped would read back wrong
    // (the timed ones do not act under a particle budget).
    settings.seed = 42;
    settings.timedParticlesPerIteration = 12'345;
    settings.timedIterationsCoverPatches = false;
    settings.incrementalTimeBudgetSeconds = 7.5;
    settings.incrementalParticleShare = 0.7;
    solution_ = new Pass1Solution(solvePass1(*scene_, settings));
    saveSolution(*solution_, temporaryFile("good"));
  }
  static void TearDownTestSuite() {
    for (const char* name : {"good", "bad"}) std::filesystem::remove(temporaryFile(name));
    delete solution_;
    delete scene_;
  }
  static RenderScene* scene_;
  static Pass1Solution* solution_;
};
RenderScene* Pass1SolutionFile::scene_ = nullptr;
Pass1Solution* Pass1SolutionFile::solution_ = nullptr;

TEST_F(Pass1SolutionFile, RoundTripKeepsEveryBit) {
  const Pass1Solution loaded = loadSolution(temporaryFile("good"), *scene_);
  const Pass1Solution& s = *solution_;
  ASSERT_EQ(loaded.hierarchy.elements().size(), s.hierarchy.elements().size());
  EXPECT_EQ(0, std::memcmp(loaded.radiosity.data(), s.radiosity.data(), s.radiosity.size() * sizeof(Rgb)));
  EXPECT_EQ(0, std::memcmp(loaded.irradiance.data(), s.irradiance.data(), s.irradiance.size() * sizeof(Rgb)));
  ASSERT_EQ(loaded.links.size(), s.links.size());
  for (size_t i = 0; i < s.links.size(); ++i) {
    EXPECT_EQ(loaded.links.all()[i].source, s.links.all()[i].source);
    EXPECT_EQ(loaded.links.all()[i].hits, s.links.all()[i].hits);
  }
  const Pass1Settings &a = loaded.settings, &b = s.settings;
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_EQ(a.timeBudgetSeconds, b.timeBudgetSeconds);
  EXPECT_EQ(a.incrementalTimeBudgetSeconds, 7.5);
  EXPECT_EQ(a.convergence, b.convergence);
  EXPECT_EQ(a.eps, b.eps);
  EXPECT_EQ(a.minAreaFraction, b.minAreaFraction);
  EXPECT_EQ(a.seed, 42u);
  EXPECT_EQ(a.particlesPerIteration, b.particlesPerIteration);
  EXPECT_EQ(a.incrementalParticleShare, 0.7);
  EXPECT_EQ(a.timedParticlesPerIteration, 12'345u);
  EXPECT_FALSE(a.timedIterationsCoverPatches);
  EXPECT_EQ(a.incrementalUnshotFraction, b.incrementalUnshotFraction);
  EXPECT_EQ(a.maxIterations, b.maxIterations);
  EXPECT_EQ(a.maxSpecularDepth, b.maxSpecularDepth);
  EXPECT_EQ(a.useClusters, b.useClusters);
  EXPECT_EQ(a.maxLinksPerElement, b.maxLinksPerElement);
  EXPECT_EQ(a.memoryLimitBytes, b.memoryLimitBytes);
  EXPECT_EQ(loaded.statistics.particles, s.statistics.particles);
  EXPECT_EQ(loaded.statistics.iterations, s.statistics.iterations);
  EXPECT_EQ(loaded.statistics.unshotFraction, s.statistics.unshotFraction);
  EXPECT_EQ(loaded.statistics.unshotDecay, s.statistics.unshotDecay);
  EXPECT_EQ(loaded.statistics.incrementalIterationsLeft, s.statistics.incrementalIterationsLeft);
  // Queries agree: leaf and value at a few points of every triangle.
  for (uint32_t t = 0; t < scene_->triangleCount(); ++t)
    for (auto [b1, b2] : {std::pair{0.2f, 0.3f}, {0.6f, 0.1f}, {0.05f, 0.9f}}) {
      const ElementId a = s.leafAt(t, b1, b2, true), b = loaded.leafAt(t, b1, b2, true);
      ASSERT_EQ(a, b);
      EXPECT_EQ(s.radiosityOf(a), loaded.radiosityOf(b));
    }
}

TEST_F(Pass1SolutionFile, RejectsAnotherScene) {
  SceneDescription other = pass1test::cornellBox(true);
  other.materials[0].baseColor.x = 0.5f;  // one albedo differs
  const RenderScene otherScene(std::move(other));
  // The message, not only the type: a truncated read would throw InputError too.
  const auto refusal = [](const RenderScene& scene) -> std::string {
    try {
      loadSolution(temporaryFile("good"), scene);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_NE(refusal(otherScene).find("was computed for another scene"), std::string::npos) << refusal(otherScene);
  // Shading normals only (mirrors and glass reflect about them): another scene too.
  SceneDescription normals = pass1test::cornellBox(true);
  normals.geometry.normals.assign(normals.geometry.positions.size(), Vec3(0, 1, 0));
  normals.geometry.normals[0] = normalize(Vec3(0.01f, 1, 0));
  const RenderScene normalScene(std::move(normals));
  SceneDescription same = pass1test::cornellBox(true);
  same.geometry.normals.assign(same.geometry.positions.size(), Vec3(0, 1, 0));
  const RenderScene sameNormals(std::move(same));
  EXPECT_NE(hashSceneForPass1(normalScene), hashSceneForPass1(sameNormals));
  EXPECT_NE(refusal(normalScene).find("was computed for another scene"), std::string::npos) << refusal(normalScene);
}

TEST_F(Pass1SolutionFile, RejectsTruncatedCorruptAndOtherVersions) {
  const std::vector<char> good = readBytes(temporaryFile("good"));
  ASSERT_GT(good.size(), 1000u);
  for (size_t keep : {size_t(0), size_t(5), size_t(31), good.size() / 2, good.size() - 1}) {
    writeBytes(temporaryFile("bad"), std::vector<char>(good.begin(), good.begin() + long(keep)));
    EXPECT_THROW(loadSolution(temporaryFile("bad"), *scene_), InputError) << "kept " << keep << " bytes";
  }
  for (size_t at : {size_t(40), good.size() / 3, good.size() - 3}) {
    std::vector<char> corrupt = good;
    corrupt[at] ^= 0x5a;
    writeBytes(temporaryFile("bad"), corrupt);
    EXPECT_THROW(loadSolution(temporaryFile("bad"), *scene_), InputError) << "byte " << at;
  }
  std::vector<char> oldVersion = good;
  oldVersion[8] = char(kSolutionFileVersion - 1);
  writeBytes(temporaryFile("bad"), oldVersion);
  try {
    loadSolution(temporaryFile("bad"), *scene_);
    ADD_FAILURE() << "an old version was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadSolution(temporaryFile("missing"), *scene_), InputError);
}

// Version 5: the volume elements of a foggy Cornell box, their scattered power and the links
// to and from them come back bit for bit; a volume index out of range is refused.
TEST(Pass1SolutionFileMedia, VolumeElementsAndTheirLinksRoundTrip) {
  SceneDescription d = pass1test::cornellBox(true);
  d.media.push_back(test::homogeneous("fog", Rgb(0.1f), Rgb(0.8f, 1.0f, 1.2f), 0.3f));
  d.sceneMedium = 0;
  const RenderScene scene(std::move(d));
  Pass1Settings settings;
  settings.particles = 60'000;
  const Pass1Solution s = solvePass1(scene, settings);
  ASSERT_GT(s.volumes.size(), 8u);
  size_t toVolume = 0, fromVolume = 0;
  for (const Link& l : s.links.all()) {
    toVolume += l.receiver.kind() == ElementKind::Volume;
    fromVolume += l.source.kind() == ElementKind::Volume;
  }
  EXPECT_GT(toVolume, 0u);
  EXPECT_GT(fromVolume, 0u);
  const std::filesystem::path file = temporaryFile("media");
  saveSolution(s, file);
  const Pass1Solution loaded = loadSolution(file, scene);
  ASSERT_EQ(loaded.volumes.size(), s.volumes.size());
  EXPECT_EQ(loaded.volumes.roots(), s.volumes.roots());
  for (size_t i = 0; i < s.volumes.size(); ++i) {
    const VolumeElement &a = loaded.volumes.elements()[i], &b = s.volumes.elements()[i];
    EXPECT_TRUE(a.lower == b.lower && a.upper == b.upper && a.parent == b.parent && a.firstChild == b.firstChild &&
                a.medium == b.medium && a.level == b.level)
        << i;
  }
  EXPECT_EQ(0, std::memcmp(loaded.volumePower.data(), s.volumePower.data(), s.volumePower.size() * sizeof(Rgb)));
  ASSERT_EQ(loaded.volumeFlow.size(), s.volumeFlow.size());
  EXPECT_EQ(0, std::memcmp(loaded.volumeFlow.data(), s.volumeFlow.data(), s.volumeFlow.size() * sizeof(Vec3)));
  EXPECT_EQ(loaded.statistics.absorbedInMediaPower, s.statistics.absorbedInMediaPower);
  EXPECT_EQ(hashSolution(loaded), hashSolution(s));
  EXPECT_EQ(loaded.volumes.albedoOf(0), s.volumes.albedoOf(0));
  const SolutionSummary summary = readSolutionSummary(file);
  EXPECT_EQ(summary.volumeElements, s.volumes.size());
  EXPECT_EQ(summary.statistics.absorbedInMediaPower, s.statistics.absorbedInMediaPower);

  // The last volume element's box (its lower corner: 61 bytes from its end) not finite.
  {
    std::vector<char> raw = readBytes(file);
    std::vector<unsigned char> broken(raw.begin() + 32, raw.end());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(broken.data() + broken.size() - 61, &nan, 4);
    const std::vector<unsigned char> notFinite = solutionFileAround(broken.data(), broken.size());
    try {
      readSolution(notFinite, "nan.tp1", scene);
      ADD_FAILURE() << "a volume element with a NaN box was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("volume element's box"), std::string::npos) << e.what();
    }
  }
  // The last volume element's firstChild (4 bytes before its level, power and flow) pointing past the end.
  std::vector<char> bytes = readBytes(file);
  std::vector<unsigned char> payload(bytes.begin() + 32, bytes.end());
  const uint32_t outside = uint32_t(s.volumes.size());
  std::memcpy(payload.data() + payload.size() - 12 - 12 - 1 - 4, &outside, 4);
  const std::vector<unsigned char> bad = solutionFileAround(payload.data(), payload.size());
  try {
    readSolution(bad, "bad.tp1", scene);
    ADD_FAILURE() << "a volume element out of range was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("volume element"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace twopass
