// Batches of animation frames (`twopass render --frames`): the camera follows its glTF
// animation, one pass 1 serves the batch, each frame has its own noise, mistakes are caught
// before any work, and a batch killed at moments chosen by watching its output and then
// resumed ends with every frame bit-identical to an uninterrupted run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.h"
#include "image/image_output.h"
#include "tests/gltf/gltf_test_util.h"

extern char** environ;

namespace twopass::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string base64(const std::vector<float>& values) {
  std::vector<uint8_t> data(values.size() * 4);
  std::memcpy(data.data(), values.data(), data.size());
  return gltf_test::base64(data);
}

// The tiny scene whose camera "cam" dollies in and turns over its first second (LINEAR
// translation and rotation), with a second camera "side" standing still; `lamp` scales the
// lamp's emission (another scene for the resume checks).
fs::path writeAnimatedScene(const fs::path& dir, float lamp = 1) {
  json d = json::parse(tinySceneGltf());
  d["scenes"][0]["nodes"].push_back(3);
  d["nodes"].push_back({{"camera", 0}, {"name", "side"}, {"translation", {0.4, 0.6, 2}}});
  d["materials"][1]["emissiveFactor"] = {lamp, lamp, lamp};
  const float s = 0.0871557f, c = 0.9961947f;  // 10 degrees about +Y
  const std::vector<float> data = {0, 1, /*translation*/ 0, 0.5f, 2, 0.2f, 0.5f, 1.5f, /*rotation*/ 0, 0, 0, 1, 0, s, 0, c};
  d["buffers"].push_back({{"byteLength", data.size() * 4}, {"uri", "data:application/octet-stream;base64," + base64(data)}});
  d["bufferViews"].push_back({{"buffer", 1}, {"byteOffset", 0}, {"byteLength", 8}});
  d["bufferViews"].push_back({{"buffer", 1}, {"byteOffset", 8}, {"byteLength", 24}});
  d["bufferViews"].push_back({{"buffer", 1}, {"byteOffset", 32}, {"byteLength", 32}});
  d["accessors"].push_back({{"bufferView", 4}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0}}, {"max", {1}}});
  d["accessors"].push_back({{"bufferView", 5}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}});
  d["accessors"].push_back({{"bufferView", 6}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}});
  d["animations"] = json::array({{{"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "translation"}}}},
                                                {{"sampler", 1}, {"target", {{"node", 2}, {"path", "rotation"}}}}}},
                                  {"samplers", {{{"input", 4}, {"output", 5}}, {{"input", 4}, {"output", 6}}}}}});
  const fs::path path = dir / "anim.gltf";
  std::ofstream(path) << d.dump(1);
  return path;
}

const std::string kCommon = " --method final --particles 20000 --spp 4 --resolution 24x24 --threads 2";

bool samePixels(const fs::path& a, const fs::path& b) {
  const RenderedImage x = readImage(a), y = readImage(b);
  if (x.width != y.width || x.height != y.height || x.layers.size() != y.layers.size()) return false;
  for (size_t k = 0; k < x.layers.size(); ++k)
    if (x.layers[k].name != y.layers[k].name || x.layers[k].pixels != y.layers[k].pixels) return false;
  return true;
}

std::string metadata(const fs::path& image, const std::string& key) {
  for (const auto& [name, value] : readImageMetadata(image))
    if (name == key) return value;
  return "";
}

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

size_t countOf(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(CliBatch, FramesFollowTheAnimationAndShareOnePass1) {
  const auto dir = freshTestDir("batch-frames");
  writeAnimatedScene(dir);
  fs::create_directories(dir / "all");
  const CommandResult batch = runTwopass("render anim.gltf --frames 0-3 --fps 4 -o 'all/a.####.exr'" + kCommon, dir);
  ASSERT_EQ(batch.exitCode, 0) << batch.err;
  EXPECT_EQ(countOf(batch.err, "(the first frame's)"), 3u) << batch.err;  // pass 1 made once
  EXPECT_NE(batch.err.find("frame 2, camera \"cam\": 3 of 4 (2 done), batch ETA"), std::string::npos) << batch.err;
  EXPECT_EQ(filesIn(dir / "all"), std::set<std::string>({"a.0000.exr", "a.0001.exr", "a.0002.exr", "a.0003.exr"}));
  // Each frame is the image a run of that frame alone makes: its pose and seed are its own.
  for (const std::string frame : {"1", "3"}) {
    const CommandResult one = runTwopass("render anim.gltf --frames " + frame + " --fps 4 -o 'one.#.exr' --quiet" + kCommon, dir);
    ASSERT_EQ(one.exitCode, 0) << one.err;
    EXPECT_TRUE(samePixels(dir / ("all/a.000" + frame + ".exr"), dir / ("one." + frame + ".exr"))) << frame;
  }
  EXPECT_FALSE(samePixels(dir / "all/a.0001.exr", dir / "all/a.0003.exr"));
  const fs::path third = dir / "all/a.0003.exr";
  EXPECT_EQ(metadata(third, "frame"), "3");
  EXPECT_EQ(metadata(third, "method"), "final");
  EXPECT_EQ(metadata(third, "spp"), "4");
  EXPECT_EQ(metadata(third, "sceneHash").size(), 16u);
  EXPECT_EQ(metadata(third, "pass1Hash").size(), 16u);
  EXPECT_EQ(metadata(third, "pass1Hash"), metadata(dir / "all/a.0000.exr", "pass1Hash"));
  EXPECT_NE(metadata(third, "seed"), metadata(dir / "all/a.0001.exr", "seed"));
}

// A camera standing still: frame 0 is the still image (the seed is kept), frame 1 has other
// noise, so that noise does not stick to the screen.
TEST(CliBatch, AStillCameraChangesItsNoiseFromFrameToFrame) {
  const auto dir = freshTestDir("batch-noise");
  writeAnimatedScene(dir);
  ASSERT_EQ(runTwopass("render anim.gltf --camera side --frames 0-1 -o 'f#.exr' --quiet" + kCommon, dir).exitCode, 0);
  ASSERT_EQ(runTwopass("render anim.gltf --camera side -o still.exr --quiet" + kCommon, dir).exitCode, 0);
  EXPECT_TRUE(samePixels(dir / "f0.exr", dir / "still.exr"));
  EXPECT_FALSE(samePixels(dir / "f1.exr", dir / "still.exr"));
  EXPECT_EQ(metadata(dir / "still.exr", "seed"), "1");
  EXPECT_EQ(metadata(dir / "still.exr", "frame"), "");
}

TEST(CliBatch, InfoSaysWhichCamerasMove) {
  const auto dir = freshTestDir("batch-info");
  writeAnimatedScene(dir);
  const CommandResult r = runTwopass("info anim.gltf", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("animated (keys from 0 to 1 s; at rest as shown)"), std::string::npos) << r.out;
  EXPECT_EQ(countOf(r.out, "animated"), 1u) << r.out;
}

TEST(CliBatch, EveryCameraOfEveryFrame) {
  const auto dir = freshTestDir("batch-cameras");
  writeAnimatedScene(dir);
  const CommandResult r = runTwopass("render anim.gltf --camera all --frames 1,3 --fps 4 -o '{camera}_{frame}.exr' --quiet" + kCommon, dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* name : {"cam_1.exr", "side_1.exr", "cam_3.exr", "side_3.exr"}) EXPECT_TRUE(fs::exists(dir / name)) << name;
  // Without -o: the scene's name, the camera's and the frame padded to four digits.
  const CommandResult plain = runTwopass("render anim.gltf --camera all --frames 2 --quiet" + kCommon, dir);
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  EXPECT_TRUE(fs::exists(dir / "anim-cam.0002.exr"));
  EXPECT_TRUE(fs::exists(dir / "anim-side.0002.exr"));
}

void expectRefusedWritingNothing(const std::string& name, const std::string& options, const std::string& message) {
  const auto dir = freshTestDir(name);
  writeAnimatedScene(dir);
  const CommandResult r = runTwopass("render anim.gltf " + options + kCommon, dir);
  EXPECT_EQ(r.exitCode, 1) << options;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_EQ(filesIn(dir), std::set<std::string>({"anim.gltf", "stdout.txt", "stderr.txt"})) << options;
}

TEST(CliBatch, MistakesAreRefusedBeforeAnyWork) {
  expectRefusedWritingNothing("batch-no-placeholder", "--frames 1-3 -o a.exr",
                              "output 'a.exr': 3 frames would all write it; put ####");
  expectRefusedWritingNothing("batch-camera-placeholder", "--camera all --frames 1-3 -o 'a.####.exr'",
                              "output 'a.####.exr': 2 cameras would all write it");
  expectRefusedWritingNothing("batch-range", "--frames 9-2 -o 'a.#.exr'", "option --frames: '9-2': the range runs backwards");
  expectRefusedWritingNothing("batch-fps", "--fps 0 --frames 1 -o 'a.#.exr'", "option --fps: expected a number from");
  expectRefusedWritingNothing("batch-folder", "--frames 1-2 -o 'missing/a.#.exr'", "directory 'missing' does not exist");
  expectRefusedWritingNothing("batch-fps-alone", "--fps 30 -o a.exr", "option --fps needs --frames");
}

// --- Resume ---------------------------------------------------------------------------

struct Running {
  pid_t pid = 0;
  fs::path err;
};

Running spawnTwopass(const fs::path& dir, const std::vector<std::string>& arguments, const std::string& errName) {
  const std::string exe = twopassExecutable().string();
  std::vector<std::string> args = {exe};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Running run{0, dir.parent_path() / (dir.filename().string() + "-" + errName)};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, 2, run.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  EXPECT_EQ(posix_spawn(&run.pid, exe.c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return run;
}

// Waits until the process's stderr holds `text` `times` times, or it ends; returns whether
// it is still running. No time limit of its own: ctest's timeout catches a hang.
bool waitForOutput(const Running& run, const std::string& text, size_t times = 1) {
  while (countOf(readText(run.err), text) < times) {
    int status = 0;
    if (waitpid(run.pid, &status, WNOHANG) == run.pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// The exit code, or 128 + the signal that ended it.
int reap(const Running& run) {
  int status = 0;
  if (waitpid(run.pid, &status, 0) != run.pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

const std::vector<std::string> kBatch = {"render", "anim.gltf", "--frames", "0-7", "--fps", "8", "--method", "final",
                                         "--particles", "20000", "--spp", "16", "--resolution", "64x64",
                                         "--threads", "2", "-o", "out/f.####.exr"};

std::vector<std::string> frameFiles() {
  std::vector<std::string> names;
  for (int f = 0; f < 8; ++f) names.push_back("f.000" + std::to_string(f) + ".exr");
  return names;
}

// Every file in out/ is a finished frame: readable in full. Temporary files of a write that
// the kill cut short may remain until the next run.
void expectOnlyCompleteFrames(const fs::path& out) {
  for (const std::string& name : filesIn(out)) {
    if (name[0] == '.') continue;
    EXPECT_NO_THROW(readImage(out / name)) << name;
  }
}

TEST(CliBatch, AKilledBatchResumesToTheUninterruptedFrames) {
  const auto reference = freshTestDir("batch-resume-reference");
  writeAnimatedScene(reference);
  fs::create_directories(reference / "out");
  const Running whole = spawnTwopass(reference, kBatch, "err.txt");
  ASSERT_EQ(reap(whole), 0) << readText(whole.err);

  const auto dir = freshTestDir("batch-resume");
  writeAnimatedScene(dir);
  fs::create_directories(dir / "out");
  // Killed once the first frame is written, then during the resumed run's pass 1, then
  // after that run's second frame; the last run goes to the end.
  struct Kill {
    std::string text;
    size_t times;
  };
  bool killedOnce = false;
  for (const Kill& kill : {Kill{"twopass: wrote", 1}, Kill{"pass1 [", 1}, Kill{"twopass: wrote", 2}}) {
    const Running run = spawnTwopass(dir, kBatch, "err.txt");
    const bool running = waitForOutput(run, kill.text, kill.times);
    if (running) ::kill(run.pid, SIGKILL);
    const int code = reap(run);
    if (running) {
      EXPECT_EQ(code, 128 + SIGKILL) << readText(run.err);
    }
    killedOnce = killedOnce || running;
    expectOnlyCompleteFrames(dir / "out");
    size_t frames = 0;
    for (const std::string& name : filesIn(dir / "out")) frames += name[0] != '.';
    if (running) {
      EXPECT_LT(frames, 8u);  // the kill landed within the batch
    }
    std::cerr << "killed after \"" << kill.text << "\" x" << kill.times << ": " << frames << " of 8 frames\n";
  }
  EXPECT_TRUE(killedOnce);
  // What a SIGKILL during a write leaves: a temporary sibling of a frame still missing.
  for (const std::string& name : frameFiles())
    if (!fs::exists(dir / "out" / name)) {
      const fs::path temporary = dir / "out" / ("." + name.substr(0, 6) + ".tmp-99999-1-2.exr");
      std::ofstream(temporary) << "cut short";
      // As old as a kill before the rerun makes it: a file written in the last seconds is left alone.
      fs::last_write_time(temporary, fs::file_time_type::clock::now() - std::chrono::minutes(1));
      break;
    }
  const Running last = spawnTwopass(dir, kBatch, "err.txt");
  ASSERT_EQ(reap(last), 0) << readText(last.err);
  std::set<std::string> expected;
  for (const std::string& name : frameFiles()) expected.insert(name);
  EXPECT_EQ(filesIn(dir / "out"), expected);  // every frame, no temporary file
  for (const std::string& name : frameFiles()) {
    EXPECT_TRUE(samePixels(dir / "out" / name, reference / "out" / name)) << name;
    for (const char* key : {"frame", "seed", "sceneHash", "pass1Hash"})
      EXPECT_EQ(metadata(dir / "out" / name, key), metadata(reference / "out" / name, key)) << name << " " << key;
  }
  // Run again: nothing is left to render.
  const Running again = spawnTwopass(dir, kBatch, "err.txt");
  EXPECT_EQ(reap(again), 0);
  EXPECT_NE(readText(again.err).find("8 of 8 frames are already rendered: nothing to do"), std::string::npos);
}

// SIGTERM, as a scheduler sends it: the frame under way stops and is not written (a resumed
// batch would take it for finished), exit code 3; the next run renders what is missing.
TEST(CliBatch, SigtermEndsTheBatchLeavingOnlyFinishedFrames) {
  const auto dir = freshTestDir("batch-sigterm");
  writeAnimatedScene(dir);
  fs::create_directories(dir / "out");
  std::vector<std::string> slow = kBatch;
  slow[11] = "1000000";  // --spp: a frame that does not end by itself
  const Running run = spawnTwopass(dir, slow, "err.txt");
  ASSERT_TRUE(waitForOutput(run, "pass2 ["));
  ::kill(run.pid, SIGTERM);
  EXPECT_EQ(reap(run), 3);
  EXPECT_NE(readText(run.err).find("frame 0 interrupted: not written"), std::string::npos) << readText(run.err);
  EXPECT_TRUE(filesIn(dir / "out").empty());
  const Running resumed = spawnTwopass(dir, kBatch, "err.txt");
  EXPECT_EQ(reap(resumed), 0);
  EXPECT_EQ(filesIn(dir / "out").size(), 8u);
}

TEST(CliBatch, AResumedBatchRefusesFramesOfAnotherScene) {
  const auto dir = freshTestDir("batch-other-scene");
  writeAnimatedScene(dir);
  ASSERT_EQ(runTwopass("render anim.gltf --frames 0-1 -o 'f.#.exr' --quiet" + kCommon, dir).exitCode, 0);
  const auto before = fs::last_write_time(dir / "f.0.exr");
  writeAnimatedScene(dir, 0.5f);  // a dimmer lamp
  const CommandResult r = runTwopass("render anim.gltf --frames 0-2 -o 'f.#.exr'" + kCommon, dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("'f.0.exr' was rendered from another scene (scene hash "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "f.2.exr"));
  EXPECT_EQ(fs::last_write_time(dir / "f.0.exr"), before);
  // --overwrite renders every frame anew; then another method is refused the same way.
  const CommandResult over = runTwopass("render anim.gltf --frames 0-2 -o 'f.#.exr' --overwrite --quiet" + kCommon, dir);
  ASSERT_EQ(over.exitCode, 0) << over.err;
  EXPECT_TRUE(fs::exists(dir / "f.2.exr"));
  EXPECT_NE(runTwopass("render anim.gltf --frames 0-3 -o 'f.#.exr' --method path --spp 4 --resolution 24x24", dir)
                .err.find("'f.0.exr' was rendered with --method final, not path"),
            std::string::npos);
  // A different pass 1 (more particles) is another solution: refused once it is known,
  // before this run writes anything.
  fs::remove(dir / "f.2.exr");
  const CommandResult other =
      runTwopass("render anim.gltf --frames 0-2 -o 'f.#.exr' --method final --particles 30000 --spp 4 --resolution 24x24", dir);
  EXPECT_EQ(other.exitCode, 1);
  EXPECT_NE(other.err.find("another pass-1 solution"), std::string::npos) << other.err;
  EXPECT_FALSE(fs::exists(dir / "f.2.exr"));
}

}  // namespace
}  // namespace twopass::test
