// Runs build/twopass as a user would, capturing exit code, stdout and stderr.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace twopass::test {

struct CommandResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};

inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

inline std::filesystem::path twopassExecutable() { return std::filesystem::path(TWOPASS_BINARY_DIR) / "twopass"; }

// A fresh, empty folder per test, under the build tree.
inline std::filesystem::path freshTestDir(const std::string& name) {
  const auto dir = std::filesystem::path(TWOPASS_BINARY_DIR) / "test-output" / "cli" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `arguments` is appended to the executable verbatim (quote paths with spaces yourself);
// `environment` (e.g. "PATH='/x'") is set for it alone.
inline CommandResult runTwopass(const std::string& arguments, const std::filesystem::path& workDir,
                                const std::string& environment = "") {
  const auto outFile = workDir / "stdout.txt";
  const auto errFile = workDir / "stderr.txt";
  const std::string command = "cd '" + workDir.string() + "' && " + environment + " '" + twopassExecutable().string() +
                              "' " + arguments +
                              " > '" + outFile.string() + "' 2> '" + errFile.string() + "' < /dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = readText(outFile);
  result.err = readText(errFile);
  return result;
}

// `twopass compare IMAGE REFERENCE --json` run in `dir`: the parsed RMSE, NaN when the command
// fails or prints no number (so that EXPECT_EQ(..., 0.0) fails then too).
inline double compareRmse(const std::string& image, const std::string& reference, const std::filesystem::path& dir) {
  const CommandResult r = runTwopass("compare '" + image + "' '" + reference + "' --json", dir);
  if (r.exitCode != 0) return std::nan("");
  const nlohmann::json json = nlohmann::json::parse(r.out, nullptr, false);
  if (json.is_discarded() || !json.contains("rmse") || !json.at("rmse").is_number()) return std::nan("");
  return json.at("rmse").get<double>();
}

// `twopass ARGS...` started in the background with its stderr in a file, for tests that act
// on what it prints (e.g. interrupt it once a render has started). Waits are for events,
// bounded only so that a broken build cannot hang the suite; no test asserts on time.
class BackgroundTwopass {
 public:
  BackgroundTwopass(const std::vector<std::string>& arguments, const std::filesystem::path& errFile)
      : errFile_(errFile) {
    std::vector<std::string> args = {twopassExecutable().string()};
    args.insert(args.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, errFile_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, args[0].c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~BackgroundTwopass() {
    if (pid_ > 0 && exitCode_ == kRunning) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  BackgroundTwopass(const BackgroundTwopass&) = delete;
  BackgroundTwopass& operator=(const BackgroundTwopass&) = delete;

  bool started() const { return pid_ > 0; }
  std::string err() const { return readText(errFile_); }

  // True once stderr holds `text`; false if the process ended first (or after ten minutes).
  bool waitForStderr(const std::string& text) {
    for (int polls = 0; polls < 60000; ++polls) {
      if (err().find(text) != std::string::npos) return true;
      if (pollExit()) return err().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  // Sends SIGINT and returns the exit code; -1 for a death by signal or if it has not ended
  // within ten minutes of the interrupt (then it is killed).
  int interruptAndWait() {
    if (pid_ <= 0) return -1;
    if (exitCode_ == kRunning) kill(pid_, SIGINT);
    for (int polls = 0; polls < 60000 && !pollExit(); ++polls) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return exitCode_ == kRunning ? -1 : exitCode_;
  }

 private:
  static constexpr int kRunning = -2;

  bool pollExit() {
    if (exitCode_ != kRunning) return true;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) != pid_) return false;
    exitCode_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return true;
  }

  std::filesystem::path errFile_;
  pid_t pid_ = 0;
  int exitCode_ = kRunning;
};

// A small valid scene: a 1 m floor quad, a 0.5 m emissive quad 1 m above facing down, a camera.
inline std::string tinySceneGltf() {
  return R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0, 1, 2]}],
  "nodes": [
    {"mesh": 0, "name": "floor"},
    {"mesh": 1, "name": "lamp", "translation": [0, 1, 0]},
    {"camera": 0, "name": "cam", "translation": [0, 0.5, 2]}
  ],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "aspectRatio": 1.0, "znear": 0.01}}],
  "materials": [
    {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0}},
    {"name": "lamp", "emissiveFactor": [1, 1, 1], "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0}}
  ],
  "meshes": [
    {"primitives": [{"attributes": {"POSITION": 0}, "indices": 2, "material": 0}]},
    {"primitives": [{"attributes": {"POSITION": 1}, "indices": 3, "material": 1}]}
  ],
  "buffers": [{"byteLength": 120, "uri": "data:application/octet-stream;base64,AAAAvwAAAAAAAAA/AAAAPwAAAAAAAAA/AAAAPwAAAAAAAAC/AAAAvwAAAAAAAAC/AACAvgAAAAAAAIC+AACAPgAAAAAAAIC+AACAPgAAAAAAAIA+AACAvgAAAAAAAIA+AAABAAIAAAACAAMAAAABAAIAAAACAAMA"}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 48},
    {"buffer": 0, "byteOffset": 96, "byteLength": 12},
    {"buffer": 0, "byteOffset": 108, "byteLength": 12}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, 0, -0.5], "max": [0.5, 0, 0.5]},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.25, 0, -0.25], "max": [0.25, 0, 0.25]},
    {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
    {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}
  ]
})";
}

inline std::filesystem::path writeTinyScene(const std::filesystem::path& dir) {
  const auto path = dir / "tiny.gltf";
  std::ofstream(path) << tinySceneGltf();
  return path;
}

}  // namespace twopass::test
