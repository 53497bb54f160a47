// `twopass pass1` and the first-pass image through the command line: a saved solution is
// reused, and a solution file that does not fit is refused with exit code 1.
#include <gtest/gtest.h>

#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;

TEST(CliPass1, SavedSolutionRendersTheSameImageAsComputingIt) {
  const auto dir = freshTestDir("pass1-roundtrip");
  writeTinyScene(dir);
  const CommandResult solve = runTwopass("pass1 tiny.gltf -o tiny.tp1 --particles 20000 --quiet", dir);
  ASSERT_EQ(solve.exitCode, 0) << solve.err;
  ASSERT_GT(fs::file_size(dir / "tiny.tp1"), 0u);
  const CommandResult loaded =
      runTwopass("render tiny.gltf --method firstpass --pass1 tiny.tp1 --resolution 24x24 -o loaded.exr -q", dir);
  ASSERT_EQ(loaded.exitCode, 0) << loaded.err;
  const CommandResult computed = runTwopass(
      "render tiny.gltf --method firstpass --particles 20000 --resolution 24x24 --preview-every 1 -o computed.exr -q",
      dir);
  ASSERT_EQ(computed.exitCode, 0) << computed.err;
  EXPECT_EQ(compareRmse("loaded.exr", "computed.exr", dir), 0.0);
}

TEST(CliPass1, CorruptOrForeignSolutionIsBadInput) {
  const auto dir = freshTestDir("pass1-bad");
  writeTinyScene(dir);
  std::ofstream(dir / "garbage.tp1") << "not a solution file at all";
  const CommandResult garbage = runTwopass("render tiny.gltf --method firstpass --pass1 garbage.tp1 -o out.exr", dir);
  EXPECT_EQ(garbage.exitCode, 1);
  EXPECT_NE(garbage.err.find("garbage.tp1"), std::string::npos) << garbage.err;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));

  // A solution of the Cornell box does not fit the tiny scene.
  const auto cornell = fs::path(TWOPASS_SOURCE_DIR) / "scenes" / "cornell-box" / "cornell-box.gltf";
  ASSERT_EQ(runTwopass("pass1 '" + cornell.string() + "' -o cornell.tp1 --particles 20000 -q", dir).exitCode, 0);
  const CommandResult foreign = runTwopass("render tiny.gltf --method firstpass --pass1 cornell.tp1 -o out.exr", dir);
  EXPECT_EQ(foreign.exitCode, 1);
  EXPECT_NE(foreign.err.find("cornell.tp1"), std::string::npos) << foreign.err;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

// `twopass compare A B --json`'s numbers, empty when it fails.
nlohmann::json compareJson(const std::string& image, const std::string& reference, const fs::path& dir) {
  const CommandResult r = runTwopass("compare '" + image + "' '" + reference + "' --json", dir);
  if (r.exitCode != 0) return {};
  const nlohmann::json json = nlohmann::json::parse(r.out, nullptr, false);
  return json.is_discarded() ? nlohmann::json{} : json;
}

// Under a memory limit of 4 MiB (the Cornell box wants about 20 at 200k particles) pass 1
// finishes, says what the limit stopped, and its solution loads; the first-pass image stays as
// close to the unlimited one as another seed's (relative MSE 0.0011 limited, 0.0016 seed 2;
// mean bias 0.08% and 0.3%, measured).
TEST(CliPass1, UnderATinyMemoryLimitPassOneFinishesWarnsAndStaysClose) {
  const auto dir = freshTestDir("pass1-memory-limit");
  const auto cornell = fs::path(TWOPASS_SOURCE_DIR) / "scenes" / "cornell-box" / "cornell-box.gltf";
  const std::string scene = std::string("'").append(cornell.string()).append("'");  // GCC 12: + warns -Wrestrict
  const CommandResult limited =
      runTwopass("pass1 " + scene + " -o limited.tp1 --particles 200000 --memory-limit 4M -q", dir);
  ASSERT_EQ(limited.exitCode, 0) << limited.err;
  EXPECT_NE(limited.err.find("memory limit of 4 MiB"), std::string::npos) << limited.err;
  EXPECT_NE(limited.err.find("stopped refining at"), std::string::npos) << limited.err;
  EXPECT_NE(limited.err.find("capped links at"), std::string::npos) << limited.err;
  const CommandResult loaded = runTwopass(
      "render " + scene + " --method firstpass --pass1 limited.tp1 --resolution 64x64 -o limited.exr -q", dir);
  ASSERT_EQ(loaded.exitCode, 0) << loaded.err;
  const CommandResult unlimited =
      runTwopass("render " + scene + " --method firstpass --particles 200000 --resolution 64x64 -o full.exr -q", dir);
  ASSERT_EQ(unlimited.exitCode, 0) << unlimited.err;
  EXPECT_EQ(unlimited.err.find("memory limit"), std::string::npos) << unlimited.err;
  const nlohmann::json difference = compareJson("limited.exr", "full.exr", dir);
  ASSERT_TRUE(difference.contains("relativeMse") && difference.contains("meanRelativeBias")) << difference.dump();
  EXPECT_LT(difference["relativeMse"].get<double>(), 0.005);
  EXPECT_LT(std::fabs(difference["meanRelativeBias"].get<double>()), 0.01);
}

TEST(CliPass1, PassOneOptionsNeedATwoPassMethod) {
  const auto dir = freshTestDir("pass1-options");
  writeTinyScene(dir);
  EXPECT_EQ(runTwopass("render tiny.gltf --pass1 x.tp1 -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method firstpass --particles 10 -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method firstpass --shading blurry -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method final --mirror-light maybe -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method path --mirror-light on -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method guided --glass-light yes -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method path --glass-light off -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method guided --roulette-cv 1 -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("render tiny.gltf --method path --roulette-cv off -o out.exr", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("pass1 tiny.gltf", dir).exitCode, 1);
  EXPECT_EQ(runTwopass("pass1 tiny.gltf -o no/such/folder/x.tp1", dir).exitCode, 1);
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

TEST(CliPass1, AbsurdPassOneOptionsAreRefusedNamingTheOption) {
  const auto dir = freshTestDir("pass1-absurd");
  writeTinyScene(dir);
  for (const char* option : {"--particles 1099511627777", "--particles 999", "--threads 100000", "--time 1e300",
                             "--time 0", "--eps 2", "--eps nan", "--min-area 0", "--seed -1"}) {
    const CommandResult r = runTwopass(std::string("pass1 tiny.gltf -o x.tp1 ") + option, dir);
    EXPECT_EQ(r.exitCode, 1) << option;
    const std::string flag = std::string(option).substr(0, std::string(option).find(' '));
    EXPECT_NE(r.err.find("option " + flag + ": expected"), std::string::npos) << option << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.tp1")) << option;
  }
}

// A time budget too short for pass 1's incremental phase is said, not silently rendered
// dark; a pass 1 that finishes it says nothing.
TEST(CliPass1, PassOneCutShortByTheTimeBudgetWarns) {
  const auto dir = freshTestDir("pass1-short");
  const auto kitchen = fs::path(TWOPASS_SOURCE_DIR) / "scenes" / "kitchen" / "kitchen.gltf";
  const CommandResult cut = runTwopass("render '" + kitchen.string() + "' --time 0.05 --resolution 16x9 -o short.exr -q", dir);
  ASSERT_EQ(cut.exitCode, 0) << cut.err;
  EXPECT_NE(cut.err.find("warning: pass 1 stopped by its time budget"), std::string::npos) << cut.err;
  EXPECT_TRUE(fs::exists(dir / "short.exr"));
  const CommandResult solved =
      runTwopass("pass1 '" + kitchen.string() + "' --particles 300000 -o kitchen.tp1 -q", dir);
  ASSERT_EQ(solved.exitCode, 0) << solved.err;
  EXPECT_EQ(solved.err.find("warning: pass 1 stopped"), std::string::npos) << solved.err;
}

// A particle budget too small for the steps a bright room needs (albedo 0.95: 135 steps of
// at least 1,000 particles) says so and names a budget that finishes; that budget does.
TEST(CliPass1, PassOneCutShortByTheParticleBudgetNamesABudgetThatFinishes) {
  const auto dir = freshTestDir("pass1-bright");
  const auto room = fs::path(TWOPASS_SOURCE_DIR) / "scenes" / "stress" / "high-albedo" / "high-albedo.gltf";
  const CommandResult cut = runTwopass("pass1 '" + room.string() + "' --particles 20000 -o short.tp1 -q", dir);
  ASSERT_EQ(cut.exitCode, 0) << cut.err;
  EXPECT_NE(cut.err.find("warning: pass 1 stopped by its particle budget"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("leaves about 0.95 of the unshot power"), std::string::npos) << cut.err;
  const std::string advice = "give --particles ";
  const size_t at = cut.err.find(advice);
  ASSERT_NE(at, std::string::npos) << cut.err;
  const uint64_t suggested = std::stoull(cut.err.substr(at + advice.size()));
  EXPECT_GE(suggested, 135'000u);
  const CommandResult finished =
      runTwopass("pass1 '" + room.string() + "' --particles " + std::to_string(suggested) + " -o room.tp1 -q", dir);
  ASSERT_EQ(finished.exitCode, 0) << finished.err;
  EXPECT_EQ(finished.err.find("warning: pass 1 stopped"), std::string::npos) << finished.err;
}

}  // namespace
}  // namespace twopass::test
