#include "scene/gltf/gltf_files.h"

#include <fstream>

namespace twopass::gltf_detail {
namespace {

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return 0;  // tinygltf's from_hex maps anything else to 0 as well
}

// The data: prefixes tinygltf decodes (tiny_gltf.h IsDataURI).
constexpr const char* kDataPrefixes[] = {
    "data:application/octet-stream;base64,", "data:image/jpeg;base64,", "data:image/png;base64,",
    "data:image/bmp;base64,", "data:image/gif;base64,", "data:text/plain;base64,",
    "data:application/gltf-buffer;base64,"};

bool isBase64Char(unsigned char c) { return std::isalnum(c) || c == '+' || c == '/'; }

bool insideFolder(const std::filesystem::path& canonical, const std::filesystem::path& folder) {
  const auto rel = canonical.lexically_relative(folder);
  return !rel.empty() && *rel.begin() != ".." && rel.native() != ".";
}

}  // namespace

std::string decodeUri(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      out += char(hexValue(uri[i + 1]) << 4 | hexValue(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

bool isDataUri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

bool isSupportedDataUri(const std::string& uri) {
  for (const char* prefix : kDataPrefixes)
    if (uri.rfind(prefix, 0) == 0) return true;
  return false;
}

size_t dataUriDecodedSize(const std::string& uri) {
  const size_t comma = uri.find(',');
  if (comma == std::string::npos) return 0;
  // tinygltf's base64 decoder stops at the first '=' or non-base64 character.
  size_t chars = 0;
  for (size_t i = comma + 1; i < uri.size() && isBase64Char(static_cast<unsigned char>(uri[i])); ++i) ++chars;
  return chars / 4 * 3 + (chars % 4 == 0 ? 0 : chars % 4 - 1);
}

ResolvedFile resolveFileUri(const LoadContext& ctx, const std::string& uri) {
  ResolvedFile r;
  const size_t colon = uri.find(':');
  const size_t slash = uri.find('/');
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash) && colon > 1) {
    r.problem = "URI scheme '" + uri.substr(0, colon) + ":' is not supported (only relative file paths and data:)";
    return r;
  }
  const std::filesystem::path given(decodeUri(uri));
  if (given.empty()) {
    r.problem = "empty URI";
    return r;
  }
  if (given.is_absolute() && !ctx.options.allowExternalFiles) {
    r.problem = "absolute path '" + given.string() + "' refused (external files are not allowed)";
    return r;
  }
  std::error_code ec;
  r.path = std::filesystem::weakly_canonical(given.is_absolute() ? given : ctx.folder / given, ec);
  if (ec) {
    r.problem = "cannot resolve '" + given.string() + "': " + ec.message();
    return r;
  }
  if (!ctx.options.allowExternalFiles && !insideFolder(r.path, ctx.folder)) {
    r.problem = "'" + given.string() + "' resolves outside the scene folder (external files are not allowed)";
    return r;
  }
  if (!std::filesystem::is_regular_file(r.path, ec)) r.problem = "file not found: " + r.path.string();
  return r;
}

tinygltf::FsCallbacks FileAccessGuard::callbacks() {
  tinygltf::FsCallbacks cb;
  cb.FileExists = &FileAccessGuard::fileExists;
  cb.ExpandFilePath = &FileAccessGuard::expandFilePath;
  cb.ReadWholeFile = &FileAccessGuard::readWholeFile;
  cb.WriteWholeFile = &FileAccessGuard::writeWholeFile;
  cb.user_data = this;
  return cb;
}

std::string FileAccessGuard::allowedPath(const std::string& path) const {
  const std::filesystem::path given(path);
  if (given.empty() || (given.is_absolute() && !ctx_.options.allowExternalFiles &&
                        !insideFolder(given.lexically_normal(), ctx_.folder)))
    return "";
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(given.is_absolute() ? given : ctx_.folder / given, ec);
  if (ec) return "";
  if (!ctx_.options.allowExternalFiles && !insideFolder(canonical, ctx_.folder)) return "";
  return canonical.string();
}

bool FileAccessGuard::fileExists(const std::string& path, void*) {
  std::error_code ec;
  return !path.empty() && std::filesystem::is_regular_file(path, ec);
}

// tinygltf hands over the decoded URI (base_dir is ""); an absolute URI stays absolute.
std::string FileAccessGuard::expandFilePath(const std::string& path, void* self) {
  return static_cast<const FileAccessGuard*>(self)->allowedPath(path);
}

bool FileAccessGuard::readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                                    void* self) {
  const auto* guard = static_cast<const FileAccessGuard*>(self);
  const std::string allowed = guard->allowedPath(path);
  if (allowed.empty() || allowed != path) {
    if (err) *err = "access refused: " + path;
    return false;
  }
  std::error_code ec;
  size_t size = size_t(std::filesystem::file_size(allowed, ec));
  if (ec) {
    if (err) *err = ec.message();
    return false;
  }
  if (auto it = guard->readLimits_.find(allowed); it != guard->readLimits_.end()) size = std::min(size, it->second);
  std::ifstream in(allowed, std::ios::binary);
  out->resize(size);
  if (!in || (size > 0 && !in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size)))) {
    if (err) *err = "read error";
    out->clear();
    return false;
  }
  return true;
}

bool FileAccessGuard::writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "the loader never writes files";
  return false;
}

}  // namespace twopass::gltf_detail
