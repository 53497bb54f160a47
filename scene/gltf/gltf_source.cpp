#include "scene/gltf/gltf_source.h"

#include <cstdint>
#include <cstring>
#include <algorithm>
#include <cctype>
#include <fstream>
#include <string_view>

namespace twopass::gltf_detail {
namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;     // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;      // "BIN\0"
constexpr size_t kMaxFileBytes = 0xFFFFFFFFu;   // tinygltf takes the size as unsigned int
// tinygltf converts extras/extensions recursively; bound the nesting so that no input can
// overflow the stack (real glTF files nest fewer than 15 levels).
constexpr int kMaxJsonDepth = 200;

uint32_t readU32(const std::vector<unsigned char>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}

std::vector<unsigned char> readWholeFile(const LoadContext& ctx) {
  std::error_code ec;
  const auto status = std::filesystem::status(ctx.file, ec);
  if (ec || !std::filesystem::exists(status)) ctx.fail("", "file not found");
  if (!std::filesystem::is_regular_file(status)) ctx.fail("", "not a regular file");
  const uintmax_t size = std::filesystem::file_size(ctx.file, ec);
  if (ec) throw SystemError(ctx.file.string() + ": cannot read: " + ec.message());
  if (size > kMaxFileBytes) ctx.fail("", "larger than 4 GB (not supported)");
  std::ifstream in(ctx.file, std::ios::binary);
  if (!in) throw SystemError(ctx.file.string() + ": cannot open for reading");
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
    throw SystemError(ctx.file.string() + ": read error");
  return bytes;
}

void parseGlbContainer(const LoadContext& ctx, GltfSource& src) {
  const auto& b = src.bytes;
  if (b.size() < 12) ctx.fail("", "truncated GLB: " + std::to_string(b.size()) + " bytes, the header alone needs 12");
  const uint32_t version = readU32(b, 4);
  if (version != 2) ctx.fail("", "GLB container version " + std::to_string(version) + " (only 2 is supported)");
  const size_t length = readU32(b, 8);
  if (length > b.size())
    ctx.fail("", "truncated GLB: the header declares " + std::to_string(length) + " bytes but the file has " +
                     std::to_string(b.size()));
  if (length < 20) ctx.fail("", "GLB without a JSON chunk (declared length " + std::to_string(length) + ")");
  src.glbLength = length;
  const size_t jsonLength = readU32(b, 12);
  if (readU32(b, 16) != kChunkJson) ctx.fail("", "the first GLB chunk is not JSON");
  if (jsonLength == 0 || 20 + jsonLength > length)
    ctx.fail("", "GLB JSON chunk length " + std::to_string(jsonLength) + " does not fit in the file (" +
                     std::to_string(length) + " bytes): truncated or corrupt");
  src.jsonOffset = 20;
  src.jsonLength = jsonLength;
  const size_t next = 20 + jsonLength;
  if (next == length) return;  // no BIN chunk
  if (next + 8 > length) ctx.fail("", "truncated GLB: incomplete chunk header at byte " + std::to_string(next));
  const size_t binLength = readU32(b, next);
  if (readU32(b, next + 4) != kChunkBin)
    ctx.fail("", "the second GLB chunk (at byte " + std::to_string(next) + ") is not BIN");
  if (next + 8 + binLength > length)
    ctx.fail("", "GLB BIN chunk length " + std::to_string(binLength) + " exceeds the file (" + std::to_string(length) +
                     " bytes): truncated or corrupt");
  // tinygltf rejects BIN chunks that break the GLB padding rule; say so with our own words.
  if (binLength < 4 || binLength % 4 != 0)
    ctx.fail("", "GLB BIN chunk length " + std::to_string(binLength) + " is not a positive multiple of 4");
  src.hasBinChunk = true;
  src.binOffset = next + 8;
  src.binLength = binLength;
}

// Finds where the nesting of objects/arrays first exceeds kMaxJsonDepth (npos: never).
size_t findExcessiveNesting(const char* text, size_t length) {
  int depth = 0;
  bool inString = false;
  for (size_t i = 0; i < length; ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\') ++i;
      else if (c == '"') inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth) return i;
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return std::string::npos;
}

}  // namespace

TextPosition textPosition(const char* text, size_t length, size_t offset) {
  TextPosition pos;
  const size_t end = std::min(offset, length);
  for (size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++pos.line;
      pos.column = 1;
    } else {
      ++pos.column;
    }
  }
  return pos;
}

GltfSource readGltfSource(const LoadContext& ctx) {
  GltfSource src;
  src.bytes = readWholeFile(ctx);
  src.binary = src.bytes.size() >= 4 && readU32(src.bytes, 0) == kGlbMagic;
  std::string ext = ctx.file.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (src.binary) {
    parseGlbContainer(ctx, src);
  } else {
    if (ext == ".glb") ctx.fail("", "not a GLB file (the 'glTF' magic is missing)");
    if (src.bytes.empty()) ctx.fail("", "empty file");
    src.jsonOffset = 0;
    src.jsonLength = src.bytes.size();
  }

  const char* text = reinterpret_cast<const char*>(src.bytes.data()) + src.jsonOffset;
  const std::string where = src.binary ? " (in the GLB JSON chunk)" : "";
  auto failAt = [&](size_t offset, const std::string& message) {
    const TextPosition p = textPosition(text, src.jsonLength, offset);
    throw InputError(ctx.file.string() + ":" + std::to_string(p.line) + ":" + std::to_string(p.column) + ": " +
                     message + where);
  };
  try {
    src.json = nlohmann::json::parse(text, text + src.jsonLength);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte counts the characters read, the offending one included.
    std::string what = e.what();
    const size_t colon = what.find(": ");  // drop "[json.exception...] parse error at line..:"
    if (colon != std::string::npos) what = what.substr(colon + 2);
    failAt(e.byte > 0 ? e.byte - 1 : 0, "malformed JSON: " + what);
  } catch (const nlohmann::json::exception& e) {
    // Number overflow ("1e999") carries no position; locate the quoted token instead.
    const std::string what = e.what();
    const size_t open = what.find("parsing '"), close = what.rfind('\'');
    if (open != std::string::npos && close > open + 9) {
      const std::string token = what.substr(open + 9, close - open - 9);
      const size_t at = std::string_view(text, src.jsonLength).find(token);
      if (at != std::string::npos) failAt(at, "malformed JSON: number out of range '" + token + "'");
    }
    ctx.fail("", "malformed JSON: " + what + where);
  }
  const size_t deep = findExcessiveNesting(text, src.jsonLength);
  if (deep != std::string::npos)
    failAt(deep, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  if (!src.json.is_object()) ctx.fail("", "the JSON root is not an object" + where);
  return src;
}

}  // namespace twopass::gltf_detail
