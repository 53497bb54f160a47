// `twopass render --method radiosity` and `--method photonmap`, the lecture's baselines: the
// EXR each writes, its options and their errors.
#include <gtest/gtest.h>

#include <span>
#include <string>
#include <utility>

#include "cli_runner.h"
#include "image/image_output.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;
using namespace twopass::test;

std::string metadata(const fs::path& image, const std::string& key) {
  for (const auto& [name, value] : readImageMetadata(image))
    if (name == "twopass:" + key || name == key) return value;
  return "";
}

// Each (arguments, expected message) exits 1 with the message and writes no image.
void expectEachRefused(const fs::path& dir, std::span<const std::pair<std::string, std::string>> cases) {
  for (const auto& [arguments, expected] : cases) {
    const CommandResult r = runTwopass("render tiny.gltf --resolution 8x8 -o out.exr " + arguments, dir);
    EXPECT_EQ(r.exitCode, 1) << arguments << ": " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << arguments << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.exr")) << arguments;
  }
}

TEST(CliRadiosity, RendersAnExrWithItsMeshAndShotsInTheMetadata) {
  const auto dir = freshTestDir("radiosity-render");
  writeTinyScene(dir);
  const CommandResult r = runTwopass(
      "render tiny.gltf --method radiosity --element-size 0.5 --unshot 0.05 --shading flat --ambient off --spp 2 "
      "--resolution 24x16 -o a.exr",
      dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(metadata(dir / "a.exr", "method"), "radiosity");
  EXPECT_EQ(metadata(dir / "a.exr", "shading"), "flat");
  EXPECT_EQ(metadata(dir / "a.exr", "ambient"), "off");
  EXPECT_GT(std::stoul(metadata(dir / "a.exr", "radiosityElements")), 0u);
  EXPECT_NE(r.err.find("elements"), std::string::npos) << r.err;
}

TEST(CliRadiosity, BadOptionsExitOneNamingTheOptionAndWriteNothing) {
  const auto dir = freshTestDir("radiosity-bad");
  writeTinyScene(dir);
  // Out-of-range numbers are checked in-process by OptionsTable.EveryNumericRange...; these
  // are the errors only a run shows.
  const std::pair<std::string, std::string> cases[] = {
      {"--method radiosity --element-size 1e-6", "--element-size"},  // too many elements, found by the mesh
      {"--method radiosity --ambient maybe", "--ambient"},
      {"--method path --element-size 0.1", "needs --method radiosity"},
      {"--method radiosity --particles 20000", "--particles needs --method"},
  };
  expectEachRefused(dir, cases);
}

TEST(CliPhotonMap, RendersAnExrWithItsMapsInTheMetadata) {
  const auto dir = freshTestDir("photonmap-render");
  writeTinyScene(dir);
  const CommandResult r = runTwopass(
      "render tiny.gltf --method photonmap --photons 3000 --caustic-photons 100 --neighbours 20 --max-radius 0.3 "
      "--photon-filter epanechnikov --gather-rays 2 --spp 2 --resolution 24x16 -o a.exr",
      dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(metadata(dir / "a.exr", "method"), "photonmap");
  EXPECT_EQ(metadata(dir / "a.exr", "photonFilter"), "epanechnikov");
  EXPECT_EQ(metadata(dir / "a.exr", "photonNeighbours"), "20");
  EXPECT_EQ(metadata(dir / "a.exr", "gatherRays"), "2");
  EXPECT_GE(std::stoul(metadata(dir / "a.exr", "photonGlobalStored")), 3000u);
  EXPECT_NE(r.err.find("3000 global"), std::string::npos) << r.err;
}

TEST(CliPhotonMap, BadOptionsExitOneNamingTheOptionAndWriteNothing) {
  const auto dir = freshTestDir("photonmap-bad");
  writeTinyScene(dir);
  const std::pair<std::string, std::string> cases[] = {
      {"--method photonmap --photons 0", "--photons"},
      {"--method photonmap --neighbours 5000", "--neighbours"},
      {"--method photonmap --max-radius -1", "--max-radius"},
      {"--method photonmap --photon-filter box", "--photon-filter"},
      {"--method photonmap --gather-rays 0", "--gather-rays"},
      {"--method path --photons 1000", "needs --method photonmap"},
      {"--method photonmap --element-size 0.5", "--element-size needs --method"},
  };
  expectEachRefused(dir, cases);
}

}  // namespace
}  // namespace twopass
