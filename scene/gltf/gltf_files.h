// URIs of buffers and images: decoding, resolution against the scene folder, and the
// tinygltf file-system callbacks that enforce "inside the scene folder only" unless
// GltfLoadOptions::allowExternalFiles.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include <tiny_gltf.h>

#include "scene/gltf/gltf_common.h"

namespace twopass::gltf_detail {

// Percent-decoding exactly as tinygltf applies it to URIs ('+' becomes a space).
std::string decodeUri(const std::string& uri);

bool isDataUri(const std::string& uri);
// A data: URI tinygltf can decode: base64 with one of its known media types.
bool isSupportedDataUri(const std::string& uri);
// Decoded size of the base64 payload of a data: URI, computed the way tinygltf decodes.
size_t dataUriDecodedSize(const std::string& uri);

struct ResolvedFile {
  std::filesystem::path path;  // canonical
  std::string problem;         // empty when the file may be read and exists
};
// Resolves a (percent-encoded) file URI against the scene folder and applies the policy.
ResolvedFile resolveFileUri(const LoadContext& ctx, const std::string& uri);

// The file-system callbacks given to tinygltf (base_dir must be "" so they see the URI).
class FileAccessGuard {
 public:
  explicit FileAccessGuard(const LoadContext& ctx) : ctx_(ctx) {}
  // Reads of this file stop after `bytes` (a buffer's byteLength; the file may be longer).
  void limitRead(const std::filesystem::path& file, size_t bytes) { readLimits_[file.string()] = bytes; }
  tinygltf::FsCallbacks callbacks();

 private:
  static bool fileExists(const std::string& path, void* self);
  static std::string expandFilePath(const std::string& path, void* self);
  static bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* self);
  static bool writeWholeFile(std::string* err, const std::string& path, const std::vector<unsigned char>& data,
                             void* self);
  std::string allowedPath(const std::string& path) const;  // "" when refused

  const LoadContext& ctx_;
  std::map<std::string, size_t> readLimits_;
};

}  // namespace twopass::gltf_detail
