// Runs build/twopass as a user would, capturing exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

// `arguments` is appended to the executable verbatim (quote paths with spaces yourself).
inline CommandResult runTwopass(const std::string& arguments, const std::filesystem::path& workDir) {
  const auto outFile = workDir / "stdout.txt";
  const auto errFile = workDir / "stderr.txt";
  const std::string command = "cd '" + workDir.string() + "' && '" + twopassExecutable().string() + "' " + arguments +
                              " > '" + outFile.string() + "' 2> '" + errFile.string() + "' < /dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = readText(outFile);
  result.err = readText(errFile);
  return result;
}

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
