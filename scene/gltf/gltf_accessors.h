// Bounds-checked views of glTF accessors (byteStride, normalized integers, u8/u16/u32).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

#include <tiny_gltf.h>

#include "core/math.h"
#include "scene/gltf/gltf_common.h"

namespace twopass::gltf_detail {

struct AccessorView {
  const unsigned char* data = nullptr;  // the first element
  size_t count = 0;
  size_t stride = 0;
  int componentType = 0;
  int components = 0;
  bool normalized = false;
  size_t accessor = 0;  // index, for messages
};

// KeyTimes: an animation sampler's input; KeyVec3 and KeyRotation: its output for a
// translation or scale, and for a rotation.
enum class AccessorUse { Position, Normal, TexCoord, Indices, KeyTimes, KeyVec3, KeyRotation };

// Checks that `accessor` exists, has a buffer view, fits in it with its stride and has the
// type `use` needs; `usage` (the JSON path that refers to it) goes into the messages.
AccessorView viewAccessor(const LoadContext& ctx, const tinygltf::Model& model, int accessor, AccessorUse use,
                          const std::string& usage);

inline Vec3 readVec3(const AccessorView& v, size_t i) {
  float f[3];
  std::memcpy(f, v.data + i * v.stride, sizeof f);
  return {f[0], f[1], f[2]};
}

Vec2 readTexCoord(const AccessorView& v, size_t i);
uint32_t readIndex(const AccessorView& v, size_t i);
// Component c of element i: a float, or a normalized integer mapped as glTF says.
double readComponent(const AccessorView& v, size_t i, int c);

}  // namespace twopass::gltf_detail
