#include "scene/gltf/gltf_accessors.h"

namespace twopass::gltf_detail {
namespace {

const char* useName(AccessorUse use) {
  switch (use) {
    case AccessorUse::Position: return "POSITION";
    case AccessorUse::Normal: return "NORMAL";
    case AccessorUse::TexCoord: return "TEXCOORD_0";
    case AccessorUse::Indices: return "indices";
    case AccessorUse::KeyTimes: return "keyframe times";
    case AccessorUse::KeyVec3: return "translation or scale keyframes";
    case AccessorUse::KeyRotation: return "rotation keyframes";
  }
  return "";
}

// Integers read as [0, 1] or [-1, 1] (KHR_mesh_quantization allows signed ones too).
bool isNormalizedInteger(const tinygltf::Accessor& a) {
  return a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                          a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                          a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                          a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT);
}

bool typeFits(const tinygltf::Accessor& a, AccessorUse use) {
  switch (use) {
    case AccessorUse::Position:
    case AccessorUse::Normal:
      return a.type == TINYGLTF_TYPE_VEC3 && a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    case AccessorUse::TexCoord:
      if (a.type != TINYGLTF_TYPE_VEC2) return false;
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) return true;
      // Integer texture coordinates must be normalized.
      return isNormalizedInteger(a);
    case AccessorUse::Indices:
      return a.type == TINYGLTF_TYPE_SCALAR && (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                                a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                                                a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    case AccessorUse::KeyTimes: return a.type == TINYGLTF_TYPE_SCALAR && a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    case AccessorUse::KeyVec3: return a.type == TINYGLTF_TYPE_VEC3 && a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    case AccessorUse::KeyRotation:
      if (a.type != TINYGLTF_TYPE_VEC4) return false;
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) return true;
      return isNormalizedInteger(a);
  }
  return false;
}

const char* typeRequirement(AccessorUse use) {
  switch (use) {
    case AccessorUse::Position:
    case AccessorUse::Normal: return "VEC3 of FLOAT";
    case AccessorUse::TexCoord: return "VEC2 of FLOAT or of normalized integers";
    case AccessorUse::Indices: return "SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT";
    case AccessorUse::KeyTimes: return "SCALAR of FLOAT";
    case AccessorUse::KeyVec3: return "VEC3 of FLOAT";
    case AccessorUse::KeyRotation: return "VEC4 of FLOAT or of normalized integers";
  }
  return "";
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

AccessorView viewAccessor(const LoadContext& ctx, const tinygltf::Model& model, int accessor, AccessorUse use,
                          const std::string& usage) {
  if (accessor < 0 || size_t(accessor) >= model.accessors.size())
    ctx.fail(usage, std::to_string(accessor) + " is not an index into /accessors");
  const std::string path = jsonPath("accessors", size_t(accessor));
  const tinygltf::Accessor& a = model.accessors[size_t(accessor)];
  if (!typeFits(a, use))
    ctx.fail(path, std::string("used as ") + useName(use) + " (by " + usage + ") but is not a " + typeRequirement(use));
  if (a.bufferView < 0)
    ctx.fail(path, "has no bufferView (all-zero or sparse-only accessors are not supported; used by " + usage + ")");
  if (size_t(a.bufferView) >= model.bufferViews.size()) ctx.fail(path + "/bufferView", "out of range");
  const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
    ctx.fail(jsonPath("bufferViews", size_t(a.bufferView)), "buffer out of range");
  const tinygltf::Buffer& buffer = model.buffers[size_t(view.buffer)];
  if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
    ctx.fail(jsonPath("bufferViews", size_t(a.bufferView)), "lies outside its buffer's data");

  const size_t componentSize = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)));
  const size_t components = size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  const size_t elementSize = componentSize * components;
  const size_t stride = view.byteStride != 0 ? view.byteStride : elementSize;
  if (stride < elementSize)
    ctx.fail(path, "byteStride " + std::to_string(stride) + " of /bufferViews/" + std::to_string(a.bufferView) +
                       " is smaller than one element (" + std::to_string(elementSize) + " bytes)");
  // Overflow-free form of byteOffset + (count - 1) * stride + elementSize <= byteLength.
  const size_t length = view.byteLength;
  const bool fits = a.count == 0 || (a.byteOffset <= length && elementSize <= length - a.byteOffset &&
                                     (a.count - 1) <= (length - a.byteOffset - elementSize) / stride);
  if (!fits)
    ctx.fail(path, "out of range: " + std::to_string(a.count) + " elements of " + std::to_string(elementSize) +
                       " bytes (stride " + std::to_string(stride) + ", byteOffset " + std::to_string(a.byteOffset) +
                       ") do not fit in /bufferViews/" + std::to_string(a.bufferView) + " (" +
                       std::to_string(length) + " bytes)");
  AccessorView v;
  v.data = buffer.data.data() + view.byteOffset + a.byteOffset;
  v.count = a.count;
  v.stride = stride;
  v.componentType = a.componentType;
  v.components = int(components);
  v.normalized = a.normalized;
  v.accessor = size_t(accessor);
  return v;
}

Vec2 readTexCoord(const AccessorView& v, size_t i) {
  const unsigned char* p = v.data + i * v.stride;
  switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return {load<float>(p), load<float>(p + 4)};
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return {p[0] / 255.0f, p[1] / 255.0f};
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return {load<uint16_t>(p) / 65535.0f, load<uint16_t>(p + 2) / 65535.0f};
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return {std::max(int8_t(p[0]) / 127.0f, -1.0f), std::max(int8_t(p[1]) / 127.0f, -1.0f)};
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return {std::max(load<int16_t>(p) / 32767.0f, -1.0f), std::max(load<int16_t>(p + 2) / 32767.0f, -1.0f)};
  }
  return {0, 0};
}

uint32_t readIndex(const AccessorView& v, size_t i) {
  const unsigned char* p = v.data + i * v.stride;
  switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<uint16_t>(p);
    default: return load<uint32_t>(p);
  }
}

double readComponent(const AccessorView& v, size_t i, int c) {
  const size_t size = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(v.componentType)));
  const unsigned char* p = v.data + i * v.stride + size_t(c) * size;
  switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0] / 255.0;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<uint16_t>(p) / 65535.0;
    case TINYGLTF_COMPONENT_TYPE_BYTE: return std::max(int8_t(p[0]) / 127.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_SHORT: return std::max(load<int16_t>(p) / 32767.0, -1.0);
  }
  return 0;
}

}  // namespace twopass::gltf_detail
