// Reading a .gltf/.glb file into memory, checking the GLB container and pre-parsing the
// JSON with nlohmann (tinygltf's own messages lack line and column).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/gltf/gltf_common.h"

namespace twopass::gltf_detail {

struct GltfSource {
  std::vector<unsigned char> bytes;  // the whole file
  bool binary = false;               // GLB container
  size_t glbLength = 0;              // GLB: the declared total length (<= bytes.size())
  size_t jsonOffset = 0, jsonLength = 0;
  bool hasBinChunk = false;
  size_t binOffset = 0, binLength = 0;  // payload of the BIN chunk
  nlohmann::json json;                  // the parsed JSON (chunk)
};

// Throws InputError for a missing file, a broken GLB container or malformed JSON
// ("<file>:<line>:<column>: ..."), SystemError when the file cannot be read.
GltfSource readGltfSource(const LoadContext& ctx);

// 1-based line and column of a byte offset in a text.
struct TextPosition {
  size_t line = 1, column = 1;
};
TextPosition textPosition(const char* text, size_t length, size_t offset);

}  // namespace twopass::gltf_detail
