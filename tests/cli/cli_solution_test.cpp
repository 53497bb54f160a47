// A pass-1 solution file is tied to its scene and its settings (issue 26): one made from a
// scene whose normals, materials, lights or media were edited since is refused, and
// `twopass info FILE` shows the settings it was computed with.
#include <gtest/gtest.h>

#include <cstring>

#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// What the edits change; the defaults are the scene the solution is computed for.
struct RoomEdits {
  float floorNormalTilt = 0;  // x component added to one floor vertex's normal
  double floorAlbedo = 0.8;
  double lightIntensity = 300;  // candela
  bool haze = false;            // a scene-filling medium
};

// A floor quad with normals, an emissive quad above it, a point light and a camera, written
// as STEM.gltf with its buffer in STEM.bin.
void writeRoom(const fs::path& dir, const std::string& stem, const RoomEdits& edits) {
  const float positions[] = {-1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1,
                             -0.25f, 1, -0.25f, 0.25f, 1, -0.25f, 0.25f, 1, 0.25f, -0.25f, 1, 0.25f};
  float normals[] = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
  normals[0] = edits.floorNormalTilt;
  const uint16_t floorIndices[] = {0, 2, 1, 0, 3, 2};
  const uint16_t lampIndices[] = {0, 1, 2, 0, 2, 3};
  std::string bin;
  auto append = [&](const void* data, size_t bytes) { bin.append(static_cast<const char*>(data), bytes); };
  append(positions, sizeof positions);
  append(normals, sizeof normals);
  append(floorIndices, sizeof floorIndices);
  append(lampIndices, sizeof lampIndices);
  json doc = json::parse(R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2, 3]}],
    "nodes": [
      {"mesh": 0, "name": "floor"}, {"mesh": 1, "name": "lamp"}, {"camera": 0, "translation": [0, 0.5, 3]},
      {"name": "bulb", "translation": [0, 0.6, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "aspectRatio": 1.0, "znear": 0.01}}],
    "materials": [
      {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0}},
      {"name": "lamp", "emissiveFactor": [1, 1, 1],
       "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0}}],
    "meshes": [
      {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]},
      {"primitives": [{"attributes": {"POSITION": 3}, "indices": 4, "material": 1}]}],
    "buffers": [{"byteLength": 168}],
    "bufferViews": [
      {"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 96, "byteLength": 48},
      {"buffer": 0, "byteOffset": 144, "byteLength": 12}, {"buffer": 0, "byteOffset": 48, "byteLength": 48},
      {"buffer": 0, "byteOffset": 156, "byteLength": 12}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]},
      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
      {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.25, 1, -0.25], "max": [0.25, 1, 0.25]},
      {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 300}]}}
  })");
  // floor positions, floor normals, floor indices, lamp positions, lamp indices
  doc["buffers"][0]["uri"] = stem + ".bin";
  doc["buffers"][0]["byteLength"] = bin.size();
  doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"][0] = edits.floorAlbedo;
  doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = edits.lightIntensity;
  if (edits.haze) {
    doc["scenes"][0]["extensions"]["TWOPASS_scene_medium"] = {{"sigmaA", {0.01, 0.01, 0.01}}, {"sigmaS", {0.1, 0.1, 0.1}}};
    doc["extensionsUsed"].push_back("TWOPASS_scene_medium");
  }
  std::ofstream(dir / (stem + ".gltf")) << doc.dump(1);
  std::ofstream(dir / (stem + ".bin"), std::ios::binary) << bin;
}

struct Edit {
  std::string name;
  RoomEdits edits;
};

void PrintTo(const Edit& e, std::ostream* os) { *os << e.name; }

class CliSolutionOfAnEditedScene : public testing::TestWithParam<Edit> {};

TEST_P(CliSolutionOfAnEditedScene, IsRefusedNamingTheFile) {
  const auto dir = freshTestDir("solution-edited-" + GetParam().name);
  writeRoom(dir, "room", RoomEdits{});
  const CommandResult solve = runTwopass("pass1 room.gltf -o room.tp1 --particles 20000 -q", dir);
  ASSERT_EQ(solve.exitCode, 0) << solve.err;
  const std::string render = " --method firstpass --pass1 room.tp1 --resolution 8x8 -q -o ";
  ASSERT_EQ(runTwopass("render room.gltf" + render + "same.exr", dir).exitCode, 0);  // the scene it was made from
  writeRoom(dir, "edited", GetParam().edits);
  const CommandResult edited = runTwopass("render edited.gltf" + render + "edited.exr", dir);
  EXPECT_EQ(edited.exitCode, 1) << edited.err;
  EXPECT_NE(edited.err.find("room.tp1: pass-1 solution file was computed for another scene"), std::string::npos)
      << edited.err;
  EXPECT_NE(edited.err.find("recompute pass 1"), std::string::npos) << edited.err;
  EXPECT_FALSE(fs::exists(dir / "edited.exr"));
}

INSTANTIATE_TEST_SUITE_P(
    Edits, CliSolutionOfAnEditedScene,
    testing::Values(Edit{"normal", {.floorNormalTilt = 0.01f}}, Edit{"material", {.floorAlbedo = 0.7}},
                    Edit{"light", {.lightIntensity = 301}}, Edit{"medium", {.haze = true}}),
    [](const testing::TestParamInfo<Edit>& info) { return info.param.name; });

// The value after "\n  KEY: " in `twopass info` output, parsed whole (NaN when absent or
// followed by anything but a unit or a parenthesis).
double infoValue(const std::string& out, const std::string& key) {
  const std::string label = "\n  " + key + ": ";
  const size_t at = out.find(label);
  if (at == std::string::npos) return std::nan("");
  const size_t begin = at + label.size(), end = out.find_first_of(" \n", begin);
  const std::string text = out.substr(begin, end - begin);
  size_t used = 0;
  double value = std::nan("");
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nan("");
  }
  return used == text.size() ? value : std::nan("");
}

std::string infoText(const std::string& out, const std::string& key) {
  const std::string label = "\n  " + key + ": ";
  const size_t at = out.find(label);
  if (at == std::string::npos) return "";
  const size_t begin = at + label.size();
  return out.substr(begin, out.find('\n', begin) - begin);
}

TEST(CliSolution, InfoShowsTheSettingsItWasComputedWith) {
  const auto dir = freshTestDir("solution-info");
  writeRoom(dir, "room", RoomEdits{});
  const CommandResult solve =
      runTwopass("pass1 room.gltf -o room.tp1 --particles 30000 --seed 7 --eps 0.002 --min-area 1e-5 "
                 "--memory-limit 3G -q",
                 dir);
  ASSERT_EQ(solve.exitCode, 0) << solve.err;
  const CommandResult info = runTwopass("info room.tp1", dir);
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_EQ(info.out.rfind("pass-1 solution: room.tp1 (version ", 0), 0u) << info.out;
  EXPECT_EQ(infoValue(info.out, "particles"), 30000.0) << info.out;
  EXPECT_EQ(infoValue(info.out, "seed"), 7.0) << info.out;
  EXPECT_EQ(float(infoValue(info.out, "eps")), 0.002f) << info.out;
  EXPECT_EQ(float(infoValue(info.out, "min area fraction")), 1e-5f) << info.out;
  EXPECT_EQ(infoValue(info.out, "time budget"), 0.0) << info.out;
  EXPECT_EQ(infoValue(info.out, "max links per element"), 24.0) << info.out;
  EXPECT_EQ(infoValue(info.out, "memory limit bytes"), 3.0 * 1024 * 1024 * 1024) << info.out;
  EXPECT_EQ(infoText(info.out, "clusters"), "yes") << info.out;
  // How it ended: within the budget, in whole iterations.
  const double shot = infoValue(info.out, "particles shot"), iterations = infoValue(info.out, "iterations");
  EXPECT_GT(shot, 0.0) << info.out;
  EXPECT_LE(shot, 30000.0) << info.out;
  EXPECT_GE(iterations, 1.0) << info.out;
  EXPECT_GT(infoValue(info.out, "emitted power"), 0.0) << info.out;

  // Another seed and a time budget are shown as given.
  ASSERT_EQ(runTwopass("pass1 room.gltf -o timed.tp1 --time 0.5 --seed 12345678901 -q", dir).exitCode, 0);
  const CommandResult timed = runTwopass("info timed.tp1", dir);
  ASSERT_EQ(timed.exitCode, 0) << timed.err;
  EXPECT_EQ(infoText(timed.out, "seed"), "12345678901") << timed.out;
  EXPECT_EQ(infoValue(timed.out, "time budget"), 0.5) << timed.out;
  EXPECT_EQ(infoValue(timed.out, "particles"), 0.0) << timed.out;  // a time budget alone
}

TEST(CliSolution, InfoOfACorruptSolutionIsBadInput) {
  const auto dir = freshTestDir("solution-info-corrupt");
  writeRoom(dir, "room", RoomEdits{});
  ASSERT_EQ(runTwopass("pass1 room.gltf -o room.tp1 --particles 20000 -q", dir).exitCode, 0);
  std::string bytes = readText(dir / "room.tp1");
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(dir / "bad.tp1", std::ios::binary) << bytes;
  const CommandResult r = runTwopass("info bad.tp1", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("bad.tp1: pass-1 solution file is corrupt (checksum mismatch)"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace twopass::test
