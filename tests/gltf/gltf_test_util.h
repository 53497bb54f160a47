// Builds small glTF files inside the tests: a JSON document plus one binary buffer, written
// as .glb, as .gltf with a data: URI, or as .gltf with an external .bin.
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass::gltf_test {

using nlohmann::json;

enum class Packing { Glb, Embedded, External };

inline std::string base64(const std::vector<uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    const uint32_t n = uint32_t(data[i]) << 16 | (i + 1 < data.size() ? uint32_t(data[i + 1]) << 8 : 0) |
                       (i + 2 < data.size() ? uint32_t(data[i + 2]) : 0);
    out += table[n >> 18 & 63];
    out += table[n >> 12 & 63];
    out += i + 1 < data.size() ? table[n >> 6 & 63] : '=';
    out += i + 2 < data.size() ? table[n & 63] : '=';
  }
  return out;
}

// A fresh folder per test under the build tree.
inline std::filesystem::path testFolder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::path(TWOPASS_BINARY_DIR) / "test_gltf_files" /
             (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeBytes(const std::filesystem::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

class GltfBuilder {
 public:
  json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<uint8_t> bin;

  // Appends raw bytes (4-aligned) as a new buffer view; returns its index.
  int addView(const void* data, size_t bytes, size_t stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (stride) view["byteStride"] = stride;
    const auto* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + bytes);
    doc["bufferViews"].push_back(view);
    return int(doc["bufferViews"].size() - 1);
  }
  int addAccessor(int view, int componentType, size_t count, const char* type, bool normalized = false,
                  size_t byteOffset = 0) {
    json a = {{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}};
    if (normalized) a["normalized"] = true;
    if (byteOffset) a["byteOffset"] = byteOffset;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size() - 1);
  }
  int addVec3(const std::vector<float>& xyz) {
    return addAccessor(addView(xyz.data(), xyz.size() * 4), 5126, xyz.size() / 3, "VEC3");
  }
  int addVec2(const std::vector<float>& uv) {
    return addAccessor(addView(uv.data(), uv.size() * 4), 5126, uv.size() / 2, "VEC2");
  }
  template <class T>
  int addIndices(const std::vector<T>& idx) {
    const int type = sizeof(T) == 1 ? 5121 : sizeof(T) == 2 ? 5123 : 5125;
    return addAccessor(addView(idx.data(), idx.size() * sizeof(T)), type, idx.size(), "SCALAR");
  }
  // A mesh with one primitive; returns the mesh index.
  int addMesh(json attributes, int indices = -1, int material = -1, int mode = -1) {
    json prim = {{"attributes", attributes}};
    if (indices >= 0) prim["indices"] = indices;
    if (material >= 0) prim["material"] = material;
    if (mode >= 0) prim["mode"] = mode;
    doc["meshes"].push_back({{"primitives", json::array({prim})}});
    return int(doc["meshes"].size() - 1);
  }
  int addNode(json node, bool root = true) {
    doc["nodes"].push_back(node);
    const int index = int(doc["nodes"].size() - 1);
    if (root) {
      if (!doc.contains("scenes")) doc["scenes"] = json::array({json{{"nodes", json::array()}}});
      doc["scenes"][0]["nodes"].push_back(index);
    }
    return index;
  }
  int addMaterial(json material) {
    doc["materials"].push_back(material);
    return int(doc["materials"].size() - 1);
  }
  // One CCW triangle (z = 0, facing +z) with normals and uvs: the simplest valid scene.
  int addTriangleMesh(int material = -1) {
    const int pos = addVec3({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int nrm = addVec3({0, 0, 1, 0, 0, 1, 0, 0, 1});
    const int uv = addVec2({0, 0, 1, 0, 0, 1});
    return addMesh({{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}, addIndices<uint16_t>({0, 1, 2}),
                   material);
  }

  std::vector<uint8_t> glbBytes(json d) const {
    if (!bin.empty()) d["buffers"] = json::array({json{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4) text += ' ';
    std::vector<uint8_t> padded = bin;
    while (padded.size() % 4) padded.push_back(0);
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    const uint32_t total = uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + padded.size()));
    u32(0x46546C67), u32(2), u32(total);
    u32(uint32_t(text.size())), u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!bin.empty()) {
      u32(uint32_t(padded.size())), u32(0x004E4942);
      out.insert(out.end(), padded.begin(), padded.end());
    }
    return out;
  }

  // Writes <folder>/<stem>.glb or .gltf (+ <stem>.bin) and returns the scene file's path.
  std::filesystem::path write(const std::filesystem::path& folder, const std::string& stem, Packing packing) const {
    json d = doc;
    if (packing == Packing::Glb) {
      const auto path = folder / (stem + ".glb");
      writeBytes(path, glbBytes(d));
      return path;
    }
    if (!bin.empty()) {
      if (packing == Packing::Embedded) {
        d["buffers"] = json::array(
            {json{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
      } else {
        writeBytes(folder / (stem + ".bin"), bin);
        d["buffers"] = json::array({json{{"byteLength", bin.size()}, {"uri", stem + ".bin"}}});
      }
    }
    const auto path = folder / (stem + ".gltf");
    writeText(path, d.dump(2));
    return path;
  }
};

// Runs `f`, expects an InputError and returns its message ("" when none was thrown).
template <class F>
std::string inputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// Runs `load` in a child process whose address space is limited to what it has now plus
// `headroomBytes`, and returns the InputError's message ("" when the child loaded the scene,
// "<out of memory>" when an allocation failed, "<crashed>" for a death by signal). Under the
// sanitizers, which reserve terabytes of shadow memory, the limit is left out.
template <class F>
std::string inputErrorWithin(size_t headroomBytes, F&& load) {
  int pipeEnds[2];
  if (pipe(pipeEnds) != 0) return "<no pipe>";
  const pid_t child = fork();
  if (child == 0) {
    close(pipeEnds[0]);
#if !defined(__SANITIZE_ADDRESS__) && !defined(TWOPASS_SANITIZE)
    size_t pages = 0;
    std::ifstream("/proc/self/statm") >> pages;
    const rlim_t limit = rlim_t(pages) * rlim_t(sysconf(_SC_PAGE_SIZE)) + headroomBytes;
    const rlimit r{limit, limit};
    setrlimit(RLIMIT_AS, &r);
#else
    (void)headroomBytes;
#endif
    std::string message;
    int code = 0;
    try {
      load();
    } catch (const InputError& e) {
      message = e.what();
    } catch (const std::bad_alloc&) {
      message = "<out of memory>";
      code = 1;
    }
    const ssize_t written = write(pipeEnds[1], message.data(), message.size());
    _exit(written == ssize_t(message.size()) ? code : 2);
  }
  close(pipeEnds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(pipeEnds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, size_t(n));
  close(pipeEnds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status)) return "<crashed>";
  return message;
}

// What inputErrorWithin allows beyond the process's size: far less than the absurd sizes the
// tests claim, far more than loading a small scene needs.
inline constexpr size_t kLoaderHeadroomBytes = size_t(256) << 20;

inline bool hasWarningContaining(const SceneDescription& s, const std::string& text) {
  for (const auto& w : s.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace twopass::gltf_test
