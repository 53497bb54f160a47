// Every scene of the library loads without unexpected warnings, has the light sources its
// README promises, and renders a small image with no NaN or infinite pixel and some light.
// scenes/manifest.json states the expectations; every glTF file under scenes/ must be in it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "firstpass_image/firstpass_image.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass2_gather/gather_integrator.h"
#include "path_tracer/path_integrator.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;

const fs::path kScenesDir = fs::path(TWOPASS_SOURCE_DIR) / "scenes";

struct SceneExpectation {
  std::string file;  // relative to scenes/
  bool emissiveSurfaces = false;
  size_t punctualLights = 0;
  std::set<std::string> expectedWarnings;  // substrings; each warning must match one
  std::set<std::string> camerasExpectedBlack;       // any light there would be a leak
  std::set<std::string> camerasLitOnlyViaSpecular;  // a tiny path-traced image may be black
  std::string openPass1Problem;  // a known, open failure of pass 1 on this scene (the test is skipped)
};

// Names the scene in test listings instead of dumping its bytes.
void PrintTo(const SceneExpectation& expectation, std::ostream* os) { *os << expectation.file; }

std::vector<SceneExpectation> loadManifest() {
  std::ifstream in(kScenesDir / "manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(in);
  std::vector<SceneExpectation> scenes;
  for (const auto& [file, entry] : manifest.at("scenes").items()) {
    SceneExpectation e;
    e.file = file;
    e.emissiveSurfaces = entry.value("emissiveSurfaces", false);
    e.punctualLights = entry.value("punctualLights", size_t(0));
    for (const auto& w : entry.value("expectedWarnings", nlohmann::json::array())) e.expectedWarnings.insert(w.get<std::string>());
    for (const auto& c : entry.value("camerasExpectedBlack", nlohmann::json::array())) e.camerasExpectedBlack.insert(c.get<std::string>());
    for (const auto& c : entry.value("camerasLitOnlyViaSpecular", nlohmann::json::array()))
      e.camerasLitOnlyViaSpecular.insert(c.get<std::string>());
    e.openPass1Problem = entry.value("openPass1Problem", std::string());
    scenes.push_back(e);
  }
  return scenes;
}

// Beauty is RGBA: sums R, G and B only (alpha is 1 everywhere); counts non-finite values.
double sumRgb(const ImageLayer& beauty, size_t& nonFinite) {
  double sum = 0;
  for (size_t i = 0; i < beauty.pixels.size(); ++i) {
    if (i % 4 == 3) continue;
    if (!std::isfinite(beauty.pixels[i])) ++nonFinite;
    else sum += beauty.pixels[i];
  }
  return sum;
}

TEST(SceneLibrary, ManifestCoversEveryGltfFile) {
  std::set<std::string> listed;
  for (const auto& e : loadManifest()) listed.insert(e.file);
  for (const auto& entry : fs::recursive_directory_iterator(kScenesDir)) {
    const auto ext = entry.path().extension();
    if (ext != ".gltf" && ext != ".glb") continue;
    const std::string relative = fs::relative(entry.path(), kScenesDir).generic_string();
    EXPECT_TRUE(listed.count(relative)) << relative << " is not in scenes/manifest.json";
  }
}

class SceneLibrary : public testing::TestWithParam<SceneExpectation> {};

TEST_P(SceneLibrary, LoadsWithExpectedLightsAndRendersFinitePixels) {
  const SceneExpectation& expected = GetParam();
  SceneDescription description = loadGltfScene(kScenesDir / expected.file);
  for (const std::string& warning : description.warnings) {
    bool known = false;
    for (const std::string& pattern : expected.expectedWarnings) known |= warning.find(pattern) != std::string::npos;
    EXPECT_TRUE(known) << "unexpected warning: " << warning;
  }
  size_t emissiveTriangles = 0;
  for (uint32_t m : description.geometry.materialIds) emissiveTriangles += description.materials[m].isEmissive();
  EXPECT_EQ(emissiveTriangles > 0, expected.emissiveSurfaces);
  EXPECT_EQ(description.lights.size(), expected.punctualLights);

  const RenderScene scene(std::move(description));
  for (size_t c = 0; c < scene.description().cameras.size(); ++c) {
    const Camera& camera = scene.description().cameras[c];
    PathTracerSettings settings;
    settings.width = 24;
    settings.height = 16;
    settings.samplesPerPixel = 4;
    settings.maxDepth = 8;
    CancelToken cancel;
    const PathRenderResult result = renderPathTraced(scene, camera, settings, cancel, nullptr);
    const ImageLayer* beauty = result.image.findLayer("");
    ASSERT_NE(beauty, nullptr);
    size_t nonFinite = 0;
    const double sum = sumRgb(*beauty, nonFinite);
    EXPECT_EQ(nonFinite, 0u) << expected.file << " camera " << camera.name;
    // The render loop drops a sample whose light is NaN or infinite: none may have been.
    EXPECT_EQ(result.nonFiniteSamples, 0u) << expected.file << " camera " << camera.name;
    if (expected.camerasExpectedBlack.count(camera.name)) {
      EXPECT_EQ(sum, 0.0) << expected.file << " camera " << camera.name << " should see no light (a leak)";
    } else if (!expected.camerasLitOnlyViaSpecular.count(camera.name)) {
      EXPECT_GT(sum, 0.0) << expected.file << " camera " << camera.name << " renders black";
    }
  }
}

TEST_P(SceneLibrary, TwoPassMethodsRenderFiniteLitImages) {
  const SceneExpectation& expected = GetParam();
  if (!expected.openPass1Problem.empty()) GTEST_SKIP() << "open pass-1 problem: " << expected.openPass1Problem;
  const RenderScene scene(loadGltfScene(kScenesDir / expected.file));
  Pass1Settings settings;
  settings.particles = 100'000;
  const Pass1Solution solution = solvePass1(scene, settings);
  EXPECT_GT(solution.leafCount(), 0u);
  // Pass 1 itself (media included: volume elements' power, links to and from them) holds no NaN.
  size_t nonFiniteValues = 0;
  for (const Rgb& v : solution.radiosity) nonFiniteValues += !std::isfinite(sumComponents(v));
  for (const Rgb& v : solution.volumePower) nonFiniteValues += !std::isfinite(sumComponents(v));
  for (const Link& l : solution.links.all()) nonFiniteValues += !std::isfinite(sumComponents(l.power));
  EXPECT_EQ(nonFiniteValues, 0u) << expected.file;
  if (!scene.description().media.empty()) {
    const Pass1Statistics& st = solution.statistics;
    EXPECT_NEAR(st.absorbedPower + st.escapedPower + st.unshotPower, st.emittedPower, 1e-5 * st.emittedPower)
        << expected.file;
  }
  for (const Camera& camera : scene.description().cameras) {
    FirstPassImageSettings imageSettings;
    imageSettings.width = 24;
    imageSettings.height = 16;
    imageSettings.samplesPerPixel = 1;
    const RenderedImage firstPass = renderFirstPassImage(scene, solution, camera, imageSettings);
    Pass2Settings gatherSettings;
    gatherSettings.width = 24;
    gatherSettings.height = 16;
    gatherSettings.samplesPerPixel = 4;
    gatherSettings.maxDepth = 8;
    const Pass2RenderResult final = renderFinalGather(scene, solution, camera, gatherSettings, CancelToken{}, nullptr);
    gatherSettings.mode = GatherMode::Guided;
    const Pass2RenderResult guided = renderFinalGather(scene, solution, camera, gatherSettings, CancelToken{}, nullptr);
    EXPECT_EQ(final.nonFiniteSamples, 0u) << expected.file << " camera " << camera.name << " method final";
    EXPECT_EQ(guided.nonFiniteSamples, 0u) << expected.file << " camera " << camera.name << " method guided";
    for (const auto& [method, image] : {std::pair<std::string, const RenderedImage*>{"firstpass", &firstPass},
                                        {"final", &final.image}, {"guided", &guided.image}}) {
      size_t nonFinite = 0;
      const double sum = sumRgb(*image->findLayer(""), nonFinite);
      const std::string where = expected.file + " camera " + camera.name + " method " + method;
      EXPECT_EQ(nonFinite, 0u) << where;
      if (expected.camerasExpectedBlack.count(camera.name)) {
        EXPECT_EQ(sum, 0.0) << where << ": light leaked into the dark room";
      } else if (method == "firstpass" || !expected.camerasLitOnlyViaSpecular.count(camera.name)) {
        EXPECT_GT(sum, 0.0) << where << " renders black";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllScenes, SceneLibrary, testing::ValuesIn(loadManifest()),
                         [](const testing::TestParamInfo<SceneExpectation>& info) {
                           std::string name = info.param.file;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace twopass
