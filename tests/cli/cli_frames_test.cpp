// Several cameras in one `twopass render`: every frame as its own run would make it, one
// output per camera through {camera}, and the mistakes caught before any work.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;

// The tiny scene with a second camera, "side", and a third whose name is not a file name.
fs::path writeThreeCameraScene(const fs::path& dir) {
  std::string gltf = tinySceneGltf();
  const std::string nodes = R"("scenes": [{"nodes": [0, 1, 2]}])";
  gltf.replace(gltf.find(nodes), nodes.size(), R"("scenes": [{"nodes": [0, 1, 2, 3, 4]}])");
  const std::string camera = R"({"camera": 0, "name": "cam", "translation": [0, 0.5, 2]})";
  gltf.replace(gltf.find(camera), camera.size(),
               camera + R"(, {"camera": 0, "name": "side", "translation": [0.4, 0.6, 2]},
    {"camera": 0, "name": "../up", "translation": [0, 0.9, 2]})");
  const auto path = dir / "three.gltf";
  std::ofstream(path) << gltf;
  return path;
}

bool identicalPixels(const fs::path& a, const fs::path& b, const fs::path& dir) {
  return compareRmse(a.string(), b.string(), dir) == 0.0;
}

TEST(CliFrames, EveryCameraInOneRunIsTheImageItsOwnRunMakes) {
  const auto dir = freshTestDir("frames");
  const fs::path scene = writeThreeCameraScene(dir);
  const std::string common = " --method final --particles 20000 --spp 2 --resolution 24x24 --quiet";
  const CommandResult batch = runTwopass("render three.gltf --camera all -o 'all_{camera}.exr'" + common, dir);
  ASSERT_EQ(batch.exitCode, 0) << batch.err;
  // "../up" is no file name: its '/' and leading dots become '_', and nothing is written above.
  for (const std::string label : {"cam", "side", "___up"}) EXPECT_TRUE(fs::exists(dir / ("all_" + label + ".exr")));
  EXPECT_FALSE(fs::exists(dir.parent_path() / "up.exr"));
  for (const std::string camera : {"cam", "side"}) {
    const CommandResult single =
        runTwopass("render three.gltf --camera " + camera + " -o one_" + camera + ".exr" + common, dir);
    ASSERT_EQ(single.exitCode, 0) << single.err;
    EXPECT_TRUE(identicalPixels(dir / ("all_" + camera + ".exr"), dir / ("one_" + camera + ".exr"), dir)) << camera;
  }
  EXPECT_FALSE(identicalPixels(dir / "all_cam.exr", dir / "all_side.exr", dir));
}

TEST(CliFrames, CamerasAreTakenOnceInTheOrderGiven) {
  const auto dir = freshTestDir("frames-order");
  writeThreeCameraScene(dir);
  const CommandResult r = runTwopass(
      "render three.gltf --method path --camera side --camera 0 --camera side --spp 1 --resolution 8x8 "
      "-o '{camera}.png'",
      dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const size_t side = r.err.find("camera \"side\""), cam = r.err.find("camera \"cam\"");
  ASSERT_NE(side, std::string::npos);
  ASSERT_NE(cam, std::string::npos);
  EXPECT_LT(side, cam);
  EXPECT_NE(r.err.find("frame 2 of 2"), std::string::npos);
  EXPECT_EQ(r.err.find("frame 3"), std::string::npos);
}

// `twopass render three.gltf OPTIONS` must fail as bad input with `message` before any work:
// nothing in the folder but the scene and the captured streams.
void expectBadInputWritingNothing(const std::string& name, const std::string& options, const std::string& message) {
  const auto dir = freshTestDir(name);
  writeThreeCameraScene(dir);
  const CommandResult r = runTwopass("render three.gltf --spp 1 --resolution 8x8 " + options, dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    EXPECT_TRUE(file == "three.gltf" || file == "stdout.txt" || file == "stderr.txt") << "written: " << file;
  }
}

TEST(CliFrames, SeveralCamerasNeedCameraInEveryOutputName) {
  expectBadInputWritingNothing("frames-one-output", "--camera all -o 'a_{camera}.exr' -o b.png",
                               "output 'b.png': 3 cameras would all write it");
}

TEST(CliFrames, AnUnknownCameraFailsBeforeAnyFrame) {
  expectBadInputWritingNothing("frames-unknown", "--camera cam --camera nosuch -o '{camera}.exr'",
                               "no camera named \"nosuch\"; available cameras: \"cam\" (0), \"side\" (1)");
}

TEST(CliFrames, WithoutOutputsEachFrameIsNamedAfterSceneAndCamera) {
  const auto dir = freshTestDir("frames-default");
  writeThreeCameraScene(dir);
  const CommandResult r = runTwopass("render three.gltf --method path --camera all --spp 1 --resolution 8x8 --quiet", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const std::string name : {"three-cam.exr", "three-side.exr", "three-___up.exr"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
}

// Ctrl-C during the first of three frames: that frame's partial image is written, exit 3,
// and no later frame is started.
TEST(CliFrames, AnInterruptEndsTheBatchAfterTheCurrentFrame) {
  const auto dir = freshTestDir("frames-interrupt");
  const fs::path scene = writeThreeCameraScene(dir);
  // Progress goes to a file: one plain line as each stage starts (cli/progress_bar.h).
  BackgroundTwopass run({"render", scene.string(), "--method", "path", "--camera", "all", "--spp", "1000000",
                         "--resolution", "64x64", "-o", (dir / "frame_{camera}.exr").string()},
                        dir / "stderr.txt");
  ASSERT_TRUE(run.started());
  // The first frame has begun rendering (its first tile is done).
  ASSERT_TRUE(run.waitForStderr("path [")) << run.err();
  const int exitCode = run.interruptAndWait();
  EXPECT_EQ(exitCode, 3);
  EXPECT_TRUE(fs::exists(dir / "frame_cam.exr"));
  EXPECT_FALSE(fs::exists(dir / "frame_side.exr"));
  EXPECT_FALSE(fs::exists(dir / "frame____up.exr"));
  EXPECT_EQ(run.err().find("frame 2 of 3"), std::string::npos) << run.err();
}

}  // namespace
}  // namespace twopass::test
