// final's bias against the path tracer on the library's rooms (issue 22): the image mean of
// `final` at default pass-1 settings within kBiasBound of a converged path-traced reference,
// beyond the two images' noise. The references (tests/scenes/references/, 64x36, 8192 spp,
// the scene's first camera) are rendered by scripts/render-references.sh; each records the
// hash of its scene's files (scripts/scene_files_hash.py), and a stale one fails with the
// command to run again.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "image/image_output.h"
#include "pass1_hmcr/pass1_solver.h"
#include "pass2_gather/gather_integrator.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;

constexpr double kBiasBound = 0.005;
constexpr int kWidth = 64, kHeight = 36, kFinalSpp = 256;

struct BiasCase {
  std::string scene;  // under scenes/
  std::string reference;  // under tests/scenes/references/
};

void PrintTo(const BiasCase& c, std::ostream* os) { *os << c.scene; }

std::string metadataValue(const RenderedImage& image, const std::string& key) {
  for (const auto& [k, v] : image.metadata)
    if (k == key) return v;
  return {};
}

// FNV-1a over the .gltf's bytes, then each buffer and image file it names (as
// scripts/scene_files_hash.py).
std::string sceneFilesHash(const fs::path& gltf) {
  auto bytesOf = [](const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  std::vector<fs::path> files{gltf};
  const nlohmann::json json = nlohmann::json::parse(bytesOf(gltf));
  for (const char* kind : {"buffers", "images"})
    for (const auto& item : json.value(kind, nlohmann::json::array()))
      if (item.contains("uri") && item["uri"].get<std::string>().rfind("data:", 0) != 0)
        files.push_back(gltf.parent_path() / item["uri"].get<std::string>());
  uint64_t h = 0xcbf29ce484222325ull;
  for (const fs::path& file : files)
    for (const char c : bytesOf(file)) h = (h ^ uint64_t(static_cast<unsigned char>(c))) * 0x100000001b3ull;
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

class FinalBias : public testing::TestWithParam<BiasCase> {};

TEST_P(FinalBias, ImageMeanWithinTheBoundOfThePathTracedReference) {
  const BiasCase& c = GetParam();
  const fs::path sceneFile = fs::path(TWOPASS_SOURCE_DIR) / "scenes" / c.scene;
  const RenderScene scene(loadGltfScene(sceneFile));
  const fs::path referenceFile = fs::path(TWOPASS_SOURCE_DIR) / "tests/scenes/references" / c.reference;
  const RenderedImage reference = readImage(referenceFile);
  ASSERT_EQ(metadataValue(reference, "sceneFilesHash"), sceneFilesHash(sceneFile))
      << referenceFile << " was rendered from another version of " << c.scene
      << ": render it again with scripts/render-references.sh";
  ASSERT_EQ(reference.width, kWidth);
  ASSERT_EQ(reference.height, kHeight);

  const Pass1Solution solution = solvePass1(scene, Pass1Settings{});
  Pass2Settings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  settings.samplesPerPixel = kFinalSpp;
  const Pass2RenderResult final =
      renderFinalGather(scene, solution, scene.description().cameras.at(0), settings, CancelToken{}, nullptr);
  const ImageLayer* a = final.image.findLayer("");
  const ImageLayer* b = reference.findLayer("");
  ASSERT_TRUE(a && b && a->pixels.size() == b->pixels.size());
  // Per pixel and channel d = final - reference: the bias is mean d / mean reference, and
  // mean d's standard error (both images' noise) is sqrt(var d / n).
  double sumD = 0, sumD2 = 0, sumB = 0;
  size_t n = 0;
  for (size_t i = 0; i < a->pixels.size(); ++i) {
    if (i % 4 == 3) continue;  // alpha
    const double d = double(a->pixels[i]) - double(b->pixels[i]);
    sumD += d, sumD2 += d * d, sumB += b->pixels[i];
    ++n;
  }
  const double meanB = sumB / double(n), meanD = sumD / double(n);
  const double standardError = std::sqrt(std::max(0.0, sumD2 / double(n) - meanD * meanD) / double(n)) / meanB;
  const double bias = meanD / meanB;
  std::printf("%s: final %+.3f%% against path, standard error %.3f%%\n", c.scene.c_str(), 100 * bias,
              100 * standardError);
  EXPECT_LT(std::fabs(bias), kBiasBound + 3 * standardError) << c.scene;
  // The bound means something only where the noise is small against it.
  EXPECT_LT(standardError, kBiasBound / 2) << c.scene << ": too noisy to test the bound";
}

INSTANTIATE_TEST_SUITE_P(LibraryRooms, FinalBias,
                         testing::Values(BiasCase{"cornell-box/cornell-box.gltf", "cornell-box.exr"},
                                         BiasCase{"simple-room/simple-room.gltf", "simple-room.exr"},
                                         BiasCase{"kitchen/kitchen.gltf", "kitchen.exr"},
                                         BiasCase{"office/office.gltf", "office.exr"}),
                         [](const testing::TestParamInfo<BiasCase>& info) {
                           std::string name = fs::path(info.param.reference).stem().string();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace twopass
