// Shared by the libFuzzer harnesses: turns one fuzz input into the files of a scene folder.
//
// An input is a scene file optionally followed by more files of its folder, each introduced
// by kFileMarker, its name and a newline:
//   <scene bytes> [ "\n#twopass-fuzz-file " NAME "\n" <bytes> ]...
// so that external buffers and images (`"uri": "scene.bin"`) are fuzzed with the scene.
// tests/fuzz/pack_corpus.py packs folders this way.
#pragma once

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace twopass::fuzz {

inline constexpr std::string_view kFileMarker = "\n#twopass-fuzz-file ";

struct FuzzFile {
  std::string name;  // no folder part, never empty
  std::string_view bytes;
};

// The scene (name "" for the caller to choose) then the extra files. Names are reduced to
// [A-Za-z0-9._-] without a leading dot, so a file cannot leave the folder.
inline std::vector<FuzzFile> splitFuzzInput(const uint8_t* data, size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<FuzzFile> files;
  size_t at = all.find(kFileMarker);
  files.push_back({"", all.substr(0, at)});
  while (at != std::string_view::npos) {
    const size_t nameStart = at + kFileMarker.size();
    const size_t nameEnd = all.find('\n', nameStart);
    if (nameEnd == std::string_view::npos) break;
    const size_t next = all.find(kFileMarker, nameEnd + 1);
    std::string name;
    for (char c : all.substr(nameStart, nameEnd - nameStart))
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-') name += c;
    while (!name.empty() && name[0] == '.') name.erase(0, 1);
    if (name.size() > 64) name.resize(64);
    if (!name.empty())
      files.push_back({name, all.substr(nameEnd + 1, next == std::string_view::npos ? next : next - nameEnd - 1)});
    at = next;
  }
  return files;
}

}  // namespace twopass::fuzz
