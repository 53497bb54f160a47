// The `twopass` command as a user meets it: exit codes, messages naming the problem,
// outputs written completely or not at all.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;

TEST(Cli, NoArgumentsPrintsUsageAndFails) {
  const auto dir = freshTestDir("no-args");
  const CommandResult r = runTwopass("", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("usage"), std::string::npos);
}

TEST(Cli, UnknownCommandFails) {
  const auto dir = freshTestDir("unknown-command");
  const CommandResult r = runTwopass("paint", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("unknown command 'paint'"), std::string::npos) << r.err;
}

TEST(Cli, RendersTinySceneToExrAndPng) {
  const auto dir = freshTestDir("render-tiny");
  writeTinyScene(dir);
  const CommandResult r = runTwopass("render tiny.gltf --method path --spp 4 --resolution 24x16 -o a.exr -o a.png --quiet", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_GT(fs::file_size(dir / "a.exr"), 0u);
  EXPECT_GT(fs::file_size(dir / "a.png"), 0u);
  EXPECT_TRUE(r.err.empty()) << "--quiet printed: " << r.err;
}

struct BadOptionCase {
  std::string arguments;
  std::string expectedInMessage;
};

void PrintTo(const BadOptionCase& c, std::ostream* os) { *os << c.arguments; }

class CliBadOption : public testing::TestWithParam<BadOptionCase> {};

TEST_P(CliBadOption, FailsWithExitOneNamingTheOptionAndWritesNothing) {
  const auto dir = freshTestDir("bad-option-" + std::to_string(std::hash<std::string>{}(GetParam().arguments)));
  writeTinyScene(dir);
  const CommandResult r = runTwopass("render tiny.gltf -o out.exr " + GetParam().arguments, dir);
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().expectedInMessage), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

INSTANTIATE_TEST_SUITE_P(
    AbsurdOptions, CliBadOption,
    testing::Values(BadOptionCase{"--spp -1", "--spp"}, BadOptionCase{"--spp 0", "--spp"},
                    BadOptionCase{"--spp 12abc", "--spp"}, BadOptionCase{"--resolution 0x0", "--resolution"},
                    BadOptionCase{"--resolution 640", "--resolution"},
                    BadOptionCase{"--resolution 100000x100000", "--resolution"},
                    BadOptionCase{"--resolution 60000x60000", "GB"}, BadOptionCase{"--time -5", "--time"},
                    BadOptionCase{"--time nan", "--time"}, BadOptionCase{"--threads 0", "--threads"},
                    BadOptionCase{"--max-depth x", "--max-depth"}, BadOptionCase{"--seed", "needs a value"},
                    BadOptionCase{"--method magic", "--method"}, BadOptionCase{"--frobnicate", "--frobnicate"},
                    BadOptionCase{"--camera nosuchcamera", "nosuchcamera"},
                    BadOptionCase{"-o picture.jpg", "picture.jpg"}, BadOptionCase{"--link-standin -1", "--link-standin"},
                    BadOptionCase{"--link-standin 0.1 --method guided", "--link-standin"},
                    BadOptionCase{"--alpha 0", "--alpha"}, BadOptionCase{"--spp 16777217", "--spp"},
                    BadOptionCase{"--spp 99999999999999999999999", "--spp"},
                    BadOptionCase{"--particles 1099511627777", "--particles"},
                    BadOptionCase{"--particles 1e30", "--particles"},
                    BadOptionCase{"--particles 18446744073709551616", "--particles"},
                    BadOptionCase{"--threads 100000", "--threads"}, BadOptionCase{"--threads -1", "--threads"},
                    BadOptionCase{"--time 1e300", "--time"}, BadOptionCase{"--time inf", "--time"},
                    BadOptionCase{"--time 1e999", "--time"}, BadOptionCase{"--resolution 65536x65536", "GB"},
                    BadOptionCase{"--resolution 4294967297x8", "--resolution"},
                    BadOptionCase{"--memory-limit 0", "--memory-limit"},
                    BadOptionCase{"--memory-limit -2G", "--memory-limit"},
                    BadOptionCase{"--memory-limit lots", "--memory-limit"},
                    BadOptionCase{"--memory-limit 2X", "--memory-limit"}),
    [](const testing::TestParamInfo<BadOptionCase>& info) {
      std::string name;
      for (char c : info.param.arguments) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

TEST(Cli, MissingSceneFileIsBadInput) {
  const auto dir = freshTestDir("missing-scene");
  const CommandResult r = runTwopass("render does-not-exist.gltf -o out.exr", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("does-not-exist.gltf"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

TEST(Cli, MalformedJsonNamesLineAndColumn) {
  const auto dir = freshTestDir("malformed-json");
  std::ofstream(dir / "broken.gltf") << "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"scenes\": [ ,\n}\n";
  const CommandResult r = runTwopass("render broken.gltf -o out.exr", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("broken.gltf"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("broken.gltf:3:"), std::string::npos) << "no line number in: " << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

TEST(Cli, FailedRenderLeavesExistingOutputUntouched) {
  const auto dir = freshTestDir("keep-existing");
  writeTinyScene(dir);
  std::ofstream(dir / "out.exr") << "previous image";
  const CommandResult r = runTwopass("render tiny.gltf --camera missing -o out.exr", dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(readText(dir / "out.exr"), "previous image");
}

// A file-size limit (ulimit -f, a quota) reached in the middle of writing the image: exit 2
// naming the output, no temporary left, the existing file intact. (Without SIGXFSZ ignored the
// kernel killed twopass mid-write and left the temporary behind.)
TEST(Cli, AFileSizeLimitMidWriteLeavesNothingHalfWritten) {
  const auto dir = freshTestDir("file-size-limit");
  writeTinyScene(dir);
  std::ofstream(dir / "out.exr") << "previous image";
  rlimit before{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
  rlimit limited = before;
  limited.rlim_cur = 16 * 1024;  // a 128x128 EXR with its layers is well above this
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
  const CommandResult r =
      runTwopass("render tiny.gltf --method path --spp 1 --resolution 128x128 -o out.exr --quiet", dir);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &before), 0);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write 'out.exr': File too large"), std::string::npos) << r.err;
  EXPECT_EQ(readText(dir / "out.exr"), "previous image");
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".out.tmp"), std::string::npos) << entry.path();
}

TEST(Cli, InfoDescribesTheScene) {
  const auto dir = freshTestDir("info");
  writeTinyScene(dir);
  const CommandResult r = runTwopass("info tiny.gltf", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("\ntriangles: 4\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lights: 2 emissive triangles"), std::string::npos) << r.out;
  // The camera's own line ("cam" alone would match the "cameras:" heading of any scene).
  EXPECT_NE(r.out.find("\ncameras: 1\n  [0] cam at (0, 0.5, 2) looking (0, 0, -1), vertical fov "), std::string::npos)
      << r.out;
}

TEST(Cli, SameSeedIsIdenticalAcrossThreadCountsAndCompareSaysSo) {
  const auto dir = freshTestDir("compare");
  writeTinyScene(dir);
  ASSERT_EQ(runTwopass("render tiny.gltf --spp 8 --resolution 32x32 --threads 1 -o one.exr -q", dir).exitCode, 0);
  ASSERT_EQ(runTwopass("render tiny.gltf --spp 8 --resolution 32x32 --threads 2 -o two.exr -q", dir).exitCode, 0);
  ASSERT_EQ(runTwopass("render tiny.gltf --spp 8 --resolution 32x32 --seed 7 -o other.exr -q", dir).exitCode, 0);
  EXPECT_EQ(compareRmse("one.exr", "two.exr", dir), 0.0);
  EXPECT_GT(compareRmse("other.exr", "one.exr", dir), 0.0);
}

// Starts `twopass render` on the tiny scene with an unreachable sample count, interrupts it
// once the progress of `stage` has been printed (the first tile of that stage is done), and
// returns its exit status (-1 for a death by signal or no end after the interrupt:
// cancellation must be noticed within one tile of one pass).
int interruptRender(const fs::path& dir, const std::string& method, const std::string& stage) {
  const auto scene = writeTinyScene(dir);
  // Progress goes to a file, so one plain line per stage start (cli/progress_bar.h); the
  // file lives beside the folder, which must hold nothing but the scene and the image.
  const fs::path errFile = dir.string() + ".stderr.txt";
  BackgroundTwopass run({"render", scene.string(), "--method", method, "--spp", "1000000", "--resolution", "64x64",
                         "-o", (dir / "partial.exr").string()},
                        errFile);
  if (!run.started()) return -1;
  EXPECT_TRUE(run.waitForStderr(stage + " [")) << run.err();
  return run.interruptAndWait();
}

void expectOnlyThePartialImageLeft(const fs::path& dir) {
  ASSERT_TRUE(fs::exists(dir / "partial.exr"));
  EXPECT_GT(fs::file_size(dir / "partial.exr"), 0u);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_TRUE(entry.path().filename() == "partial.exr" || entry.path().extension() == ".gltf")
        << "left behind: " << entry.path();
}

TEST(Cli, InterruptWritesThePartialImageAndExitsThree) {
  const auto dir = freshTestDir("interrupt");
  EXPECT_EQ(interruptRender(dir, "path", "path"), 3);
  expectOnlyThePartialImageLeft(dir);
}

TEST(Cli, InterruptDuringTheFinalGatherWritesThePartialImageAndExitsThree) {
  const auto dir = freshTestDir("interrupt-final");
  EXPECT_EQ(interruptRender(dir, "final", "pass2"), 3);
  expectOnlyThePartialImageLeft(dir);
}

}  // namespace
}  // namespace twopass::test
