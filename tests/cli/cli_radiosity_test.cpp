// `twopass render --method radiosity`: the EXR it writes, its options and their errors.
#include <gtest/gtest.h>

#include <string>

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
  for (const auto& [arguments, expected] : cases) {
    const CommandResult r = runTwopass("render tiny.gltf --resolution 8x8 -o out.exr " + arguments, dir);
    EXPECT_EQ(r.exitCode, 1) << arguments << ": " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << arguments << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.exr")) << arguments;
  }
}

}  // namespace
}  // namespace twopass
