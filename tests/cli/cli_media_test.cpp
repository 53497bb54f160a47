// `twopass info` on a scene with media: each medium's coefficients, albedo, mean free path
// and optical depth across its bounds; an open volume is refused with exit code 1. `render`
// on it: the path tracer's volume layer, the other methods' warning, no output on bad media.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>

#include "cli_runner.h"
#include "tests/gltf/gltf_test_util.h"

namespace twopass::test {
namespace {

using gltf_test::GltfBuilder;
using gltf_test::json;
using gltf_test::Packing;

// A 1 m cube of a volume-only material (sigma_t (2, 2, 3) 1/m) on a floor triangle, in air
// (sigma_s 0.1 1/m): both bounding boxes are the unit cube, diagonal sqrt(3) m.
void writeFogBox(const std::filesystem::path& dir, bool open, bool lit = false) {
  GltfBuilder b;
  b.addNode({{"mesh", lit ? b.addTriangleMesh(b.addMaterial({{"name", "lamp"}, {"emissiveFactor", {1, 1, 1}}}))
                          : b.addTriangleMesh()}});
  const std::vector<float> corners = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
  std::vector<uint16_t> triangles = {0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5, 0, 1, 5, 0, 5, 4,
                                     2, 6, 7, 2, 7, 3, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};
  if (open) triangles.resize(triangles.size() - 3);
  const int material = b.addMaterial(
      {{"name", "fog-box"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
       {"extensions",
        {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
         {"KHR_materials_ior", {{"ior", 1.0}}},
         {"TWOPASS_materials_medium", {{"sigmaA", {1, 2, 3}}, {"sigmaS", {1, 0, 0}}, {"g", 0.5}}}}}});
  const int mesh = b.addMesh({{"POSITION", b.addVec3(corners)}}, b.addIndices(triangles), material);
  b.doc["meshes"][size_t(mesh)]["name"] = "box";
  b.addNode({{"mesh", mesh}});
  b.doc["scenes"][0]["extensions"]["TWOPASS_scene_medium"] = {{"sigmaS", {0.1, 0.1, 0.1}}};
  b.write(dir, "fog", Packing::Embedded);
}

TEST(CliInfo, ListsEachMedium) {
  const auto dir = freshTestDir("info-media");
  writeFogBox(dir, false);
  const CommandResult r = runTwopass("info fog.gltf", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* line : {
           "media: 2 (rendered by --method path and firstpass, computed by pass 1; final and guided treat them as "
           "vacuum)",
           "  [0] fog-box: inside material 'fog-box'",
           "      sigma_a (1, 2, 3) 1/m, sigma_s (1, 0, 0) 1/m, g 0.5",
           "      albedo (0.5, 0, 0), mean free path (0.5, 0.5, 0.3333) m",
           "      optical depth (3.464, 3.464, 5.196) across 1.73205 m (the diagonal of the material's triangles' "
           "bounding box)",
           "  [1] scene: fills the scene",
           "      albedo (1, 1, 1), mean free path (10, 10, 10) m",
           "      optical depth (0.1732, 0.1732, 0.1732) across 1.73205 m (the diagonal of the scene's bounding box)",
       })
    // Whole lines: "g 0.5" alone would also pass "g 0.55".
    EXPECT_NE(r.out.find(std::string(1, '\n').append(line).append(1, '\n')), std::string::npos) << line << "\n" << r.out;
}

TEST(CliInfo, OpenVolumeIsBadInput) {
  const auto dir = freshTestDir("info-media-open");
  writeFogBox(dir, true);
  const CommandResult r = runTwopass("info fog.gltf", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("fog.gltf: /meshes/1 (\"box\"): the volume of material 'fog-box' is not closed: 3 open edges"),
            std::string::npos)
      << r.err;
}

// The channel names of an EXR the command wrote ("volume.R", ...).
std::vector<std::string> exrChannels(const std::filesystem::path& file) {
  auto input = OIIO::ImageInput::open(file.string());
  return input ? input->spec().channelnames : std::vector<std::string>{};
}

TEST(CliRenderMedia, ThePathTracerWritesTheVolumeLayer) {
  const auto dir = freshTestDir("render-media");
  writeFogBox(dir, false, true);
  const CommandResult r = runTwopass("render fog.gltf --method path --spp 2 --resolution 16x12 -o fog.exr --quiet", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("participating media"), std::string::npos) << r.err;
  const std::vector<std::string> channels = exrChannels(dir / "fog.exr");
  for (const char* channel : {"volume.R", "volume.G", "volume.B"})
    EXPECT_NE(std::find(channels.begin(), channels.end(), channel), channels.end()) << channel;
}

// Every method renders media now (issue 24, pass 2): final and guided say nothing about vacuum.
TEST(CliRenderMedia, GatherMethodsRenderMediaWithoutWarning) {
  const auto dir = freshTestDir("render-media-final");
  writeFogBox(dir, false, true);
  for (const char* method : {"final", "guided"}) {
    const CommandResult r = runTwopass(std::string("render fog.gltf --method ") + method +
                                           " --particles 2000 --spp 1 --resolution 16x12 -o fog.exr --quiet",
                                       dir);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("participating media"), std::string::npos) << method << ": " << r.err;
  }
}

// Pass 1 computes media (issue 24): no warning, and the solution lists its volume elements.
TEST(CliPass1Media, Pass1ComputesMediaAndInfoListsVolumeElements) {
  const auto dir = freshTestDir("pass1-media");
  writeFogBox(dir, false, true);
  const CommandResult r = runTwopass("pass1 fog.gltf -o fog.tp1 --particles 20000 --quiet", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("participating media"), std::string::npos) << r.err;
  const CommandResult info = runTwopass("info fog.tp1", dir);
  ASSERT_EQ(info.exitCode, 0) << info.err;
  const size_t at = info.out.find("  volume elements: ");
  ASSERT_NE(at, std::string::npos) << info.out;
  EXPECT_GT(std::stoul(info.out.substr(at + 19)), 1ul) << info.out;
  EXPECT_NE(info.out.find("  absorbed in media: "), std::string::npos) << info.out;
}

TEST(CliRenderMedia, BadMediaWriteNothing) {
  const auto dir = freshTestDir("render-media-open");
  writeFogBox(dir, true);
  const CommandResult r = runTwopass("render fog.gltf --method path --spp 1 -o fog.exr", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("/meshes/1 (\"box\"): the volume of material 'fog-box' is not closed"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "fog.exr"));
}

}  // namespace
}  // namespace twopass::test
