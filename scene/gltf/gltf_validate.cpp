#include "scene/gltf/gltf_validate.h"

#include <set>

namespace twopass::gltf_detail {
namespace {

using nlohmann::json;

const char* const kTopLevelArrays[] = {"accessors", "animations", "buffers", "bufferViews", "cameras",
                                       "images",    "materials",  "meshes",  "nodes",       "samplers",
                                       "scenes",    "skins",      "textures"};

const std::set<std::string> kSupportedExtensions = {
    "KHR_lights_punctual",  "KHR_materials_emissive_strength", "KHR_materials_transmission",
    "KHR_materials_ior",    "KHR_materials_specular",          "KHR_materials_volume",
    "KHR_materials_volume_scatter", "TWOPASS_materials_medium", "TWOPASS_scene_medium"};

std::string describe(const json& v) {
  std::string s = v.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

class Validator {
 public:
  Validator(const LoadContext& ctx, const GltfSource& src, FileAccessGuard& guard)
      : ctx_(ctx), src_(src), root_(src.json), guard_(guard) {}

  void run() {
    checkAsset();
    for (const char* name : kTopLevelArrays) checkArrayOfObjects(name);
    if (const json* lights = punctualLightsArray(root_)) {
      if (!lights->is_array()) ctx_.fail("/extensions/KHR_lights_punctual/lights", "must be an array");
      for (size_t i = 0; i < lights->size(); ++i) {
        const json& light = (*lights)[i];
        const std::string lp = "/extensions/KHR_lights_punctual/lights/" + std::to_string(i);
        if (!light.is_object()) ctx_.fail(lp, "must be an object");
        if (!light.contains("type") || !light["type"].is_string()) ctx_.fail(lp + "/type", "missing or not a string");
        if (light["type"] == "spot" && (!light.contains("spot") || !light["spot"].is_object()))
          ctx_.fail(lp + "/spot", "a spot light needs a 'spot' object");
      }
    }
    index(root_, "scene", "", "scenes");
    forEach("scenes", [&](const json& s, const std::string& p) { indexArray(s, "nodes", p, "nodes"); });
    forEach("nodes", [&](const json& n, const std::string& p) { checkNode(n, p); });
    forEach("meshes", [&](const json& m, const std::string& p) { checkMesh(m, p); });
    forEach("accessors", [&](const json& a, const std::string& p) { checkAccessor(a, p); });
    forEach("cameras", [&](const json& c, const std::string& p) { checkCamera(c, p); });
    forEach("buffers", [&](const json& b, const std::string& p) { checkBuffer(b, p); });
    forEach("bufferViews", [&](const json& v, const std::string& p) { checkBufferView(v, p); });
    forEach("images", [&](const json& i, const std::string& p) { checkImage(i, p); });
    forEach("textures", [&](const json& t, const std::string& p) {
      index(t, "source", p, "images");
      index(t, "sampler", p, "samplers");
    });
    forEach("materials", [&](const json& m, const std::string& p) {
      auto pbr = m.find("pbrMetallicRoughness");
      if (pbr == m.end()) return;
      if (!pbr->is_object()) ctx_.fail(p + "/pbrMetallicRoughness", "must be an object");
      auto tex = pbr->find("baseColorTexture");
      if (tex == pbr->end()) return;
      const std::string tp = p + "/pbrMetallicRoughness/baseColorTexture";
      if (!tex->is_object() || !tex->contains("index")) ctx_.fail(tp, "must be an object with an index");
      index(*tex, "index", tp, "textures");
    });
  }

 private:
  size_t count(const char* array) const {
    auto it = root_.find(array);
    return it == root_.end() ? 0 : it->size();
  }

  template <class F>
  void forEach(const char* array, F&& f) {
    auto it = root_.find(array);
    if (it == root_.end()) return;
    for (size_t i = 0; i < it->size(); ++i) f((*it)[i], jsonPath(array, i));
  }

  // The value of obj[key] as an index into the top-level array `target`; -1 when absent.
  int64_t index(const json& obj, const char* key, const std::string& path, const char* target,
                size_t targetCount = SIZE_MAX) {
    auto it = obj.find(key);
    if (it == obj.end()) return -1;
    return checkIndexValue(*it, path + "/" + key, target, targetCount);
  }

  int64_t checkIndexValue(const json& v, const std::string& path, const char* target, size_t targetCount) {
    const size_t n = targetCount == SIZE_MAX ? count(target) : targetCount;
    if (!v.is_number_integer() || v.get<int64_t>() < 0 || uint64_t(v.get<int64_t>()) >= n) {
      ctx_.fail(path, describe(v) + " is not an index into /" + target +
                          (n == 0 ? std::string(" (there are none)") : " (0.." + std::to_string(n - 1) + ")"));
    }
    return v.get<int64_t>();
  }

  void indexArray(const json& obj, const char* key, const std::string& path, const char* target) {
    auto it = obj.find(key);
    if (it == obj.end()) return;
    if (!it->is_array()) ctx_.fail(path + "/" + key, "must be an array of indices into /" + std::string(target));
    for (size_t i = 0; i < it->size(); ++i)
      checkIndexValue((*it)[i], path + "/" + key + "/" + std::to_string(i), target, SIZE_MAX);
  }

  uint64_t unsignedValue(const json& obj, const char* key, const std::string& path, bool required,
                         uint64_t fallback = 0) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) ctx_.fail(path, std::string("'") + key + "' is missing");
      return fallback;
    }
    if (!it->is_number_integer() || it->get<int64_t>() < 0)
      ctx_.fail(path + "/" + key, describe(*it) + " is not a non-negative integer");
    return uint64_t(it->get<int64_t>());
  }

  // The accessor and camera properties tinygltf requires (it reports them without a path).
  void checkAccessor(const json& a, const std::string& path) {
    index(a, "bufferView", path, "bufferViews");
    unsignedValue(a, "count", path, true);
    const int64_t type = int64_t(unsignedValue(a, "componentType", path, true));
    if (type < 5120 || type > 5126 || type == 5124)
      ctx_.fail(path + "/componentType", std::to_string(type) + " is not a glTF component type");
    static const std::set<std::string> kTypes = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
    if (!a.contains("type") || !a["type"].is_string() || !kTypes.count(a["type"].get<std::string>()))
      ctx_.fail(path + "/type", "missing or not one of SCALAR, VEC2..4, MAT2..4");
  }

  void checkCamera(const json& c, const std::string& path) {
    if (!c.contains("type") || !c["type"].is_string()) ctx_.fail(path + "/type", "missing or not a string");
    const std::string type = c["type"].get<std::string>();
    if (type != "perspective" && type != "orthographic")
      ctx_.fail(path + "/type", "'" + type + "' is neither perspective nor orthographic");
    if (!c.contains(type) || !c[type].is_object()) ctx_.fail(path + "/" + type, "missing or not an object");
    const json& params = c[type];
    const auto required = type == "perspective" ? std::vector<const char*>{"yfov", "znear"}
                                                : std::vector<const char*>{"xmag", "ymag", "zfar", "znear"};
    for (const char* key : required)
      if (!params.contains(key) || !params[key].is_number())
        ctx_.fail(path + "/" + type + "/" + key, "missing or not a number");
  }

  void checkAsset() {
    auto asset = root_.find("asset");
    if (asset == root_.end() || !asset->is_object()) ctx_.fail("/asset", "missing (not a glTF 2.0 file?)");
    auto version = asset->find("version");
    if (version == asset->end() || !version->is_string()) ctx_.fail("/asset/version", "missing or not a string");
    const std::string v = version->get<std::string>();
    if (v.rfind("2.", 0) != 0) ctx_.fail("/asset/version", "glTF version '" + v + "' is not supported (only 2.x)");
  }

  void checkArrayOfObjects(const char* name) {
    auto it = root_.find(name);
    if (it == root_.end()) return;
    if (!it->is_array()) ctx_.fail(std::string("/") + name, "must be an array of objects");
    for (size_t i = 0; i < it->size(); ++i)
      if (!(*it)[i].is_object()) ctx_.fail(jsonPath(name, i), "must be an object");
  }

  void checkNode(const json& node, const std::string& path) {
    index(node, "mesh", path, "meshes");
    index(node, "camera", path, "cameras");
    index(node, "skin", path, "skins");
    indexArray(node, "children", path, "nodes");
    for (const char* key : {"matrix", "translation", "rotation", "scale"}) {
      auto it = node.find(key);
      if (it == node.end()) continue;
      const size_t expected = key[0] == 'm' ? 16 : key[0] == 'r' ? 4 : 3;
      bool ok = it->is_array() && it->size() == expected;
      for (size_t i = 0; ok && i < it->size(); ++i) ok = (*it)[i].is_number();
      if (!ok) ctx_.fail(path + "/" + key, "must be an array of " + std::to_string(expected) + " numbers");
    }
    auto ext = node.find("extensions");
    if (ext == node.end() || !ext->is_object()) return;
    auto lp = ext->find("KHR_lights_punctual");
    if (lp == ext->end()) return;
    const std::string lpPath = path + "/extensions/KHR_lights_punctual";
    if (!lp->is_object() || !lp->contains("light")) ctx_.fail(lpPath, "must be an object with a light index");
    const json* lights = punctualLightsArray(root_);
    checkIndexValue((*lp)["light"], lpPath + "/light", "extensions/KHR_lights_punctual/lights",
                    lights ? lights->size() : 0);
  }

  void checkMesh(const json& mesh, const std::string& path) {
    auto prims = mesh.find("primitives");
    if (prims == mesh.end() || !prims->is_array()) ctx_.fail(path + "/primitives", "missing or not an array");
    for (size_t k = 0; k < prims->size(); ++k) {
      const json& prim = (*prims)[k];
      const std::string pp = path + "/primitives/" + std::to_string(k);
      if (!prim.is_object()) ctx_.fail(pp, "must be an object");
      auto attrs = prim.find("attributes");
      if (attrs == prim.end() || !attrs->is_object()) ctx_.fail(pp + "/attributes", "missing or not an object");
      for (auto it = attrs->begin(); it != attrs->end(); ++it)
        checkIndexValue(it.value(), pp + "/attributes/" + it.key(), "accessors", SIZE_MAX);
      const int64_t indices = index(prim, "indices", pp, "accessors");
      // tinygltf rejects (without a path) an index accessor that has no buffer view.
      if (indices >= 0 && !root_["accessors"][size_t(indices)].contains("bufferView"))
        ctx_.fail(jsonPath("accessors", size_t(indices)),
                  "index accessor (used by " + pp + "/indices) has no bufferView");
      index(prim, "material", pp, "materials");
      auto mode = prim.find("mode");
      if (mode != prim.end() && (!mode->is_number_integer() || mode->get<int64_t>() < 0 || mode->get<int64_t>() > 6))
        ctx_.fail(pp + "/mode", describe(*mode) + " is not a primitive mode (0..6)");
    }
  }

  void checkBuffer(const json& buffer, const std::string& path) {
    const uint64_t byteLength = unsignedValue(buffer, "byteLength", path, true);
    auto uriIt = buffer.find("uri");
    if (uriIt == buffer.end()) {
      if (!src_.binary) ctx_.fail(path, "has no uri (only a .glb can hold its buffer in the file)");
      if (path != "/buffers/0") ctx_.fail(path, "has no uri (only /buffers/0 can be the GLB BIN chunk)");
      if (!src_.hasBinChunk) ctx_.fail(path, "refers to the GLB BIN chunk, but the file has none");
      if (byteLength > src_.binLength)
        ctx_.fail(path, "short buffer: byteLength is " + std::to_string(byteLength) + " but the GLB BIN chunk holds " +
                            std::to_string(src_.binLength) + " bytes");
      if (byteLength == 0) ctx_.fail(path + "/byteLength", "must be at least 1");
      return;
    }
    if (!uriIt->is_string()) ctx_.fail(path + "/uri", "must be a string");
    const std::string uri = uriIt->get<std::string>();
    if (isDataUri(uri)) {
      if (!isSupportedDataUri(uri))
        ctx_.fail(path + "/uri", "unsupported data: URI (expected base64 application/octet-stream or gltf-buffer)");
      const size_t held = dataUriDecodedSize(uri);
      if (held != byteLength)
        ctx_.fail(path, (held < byteLength ? "short buffer: " : "") + std::string("the data: URI holds ") +
                            std::to_string(held) + " bytes but byteLength is " + std::to_string(byteLength) +
                            (held > byteLength ? " (they must match)" : ""));
      return;
    }
    const ResolvedFile file = resolveFileUri(ctx_, uri);
    if (!file.problem.empty()) ctx_.fail(path + "/uri", file.problem);
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(file.path, ec);
    if (ec) ctx_.fail(path + "/uri", "cannot read " + file.path.string() + ": " + ec.message());
    if (size < byteLength)
      ctx_.fail(path, "short buffer: '" + uri + "' has " + std::to_string(size) + " bytes but byteLength is " +
                          std::to_string(byteLength));
    if (byteLength == 0) ctx_.fail(path + "/byteLength", "must be at least 1");
    guard_.limitRead(file.path, size_t(byteLength));
  }

  void checkBufferView(const json& view, const std::string& path) {
    if (!view.contains("buffer")) ctx_.fail(path, "'buffer' is missing");
    const int64_t buffer = index(view, "buffer", path, "buffers");
    const uint64_t offset = unsignedValue(view, "byteOffset", path, false);
    const uint64_t length = unsignedValue(view, "byteLength", path, true);
    const uint64_t stride = unsignedValue(view, "byteStride", path, false);
    if (view.contains("byteStride") && (stride < 4 || stride > 252 || stride % 4 != 0))
      ctx_.fail(path + "/byteStride", std::to_string(stride) + " is not a multiple of 4 in 4..252");
    const uint64_t bufferLength = root_["buffers"][size_t(buffer)].value("byteLength", uint64_t(0));
    if (length == 0) ctx_.fail(path + "/byteLength", "must be at least 1");
    if (offset > bufferLength || length > bufferLength - offset)
      ctx_.fail(path, "bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) +
                          " lie outside /buffers/" + std::to_string(buffer) + " (" + std::to_string(bufferLength) +
                          " bytes)");
  }

  void checkImage(const json& image, const std::string& path) {
    const bool hasUri = image.contains("uri"), hasView = image.contains("bufferView");
    if (hasUri == hasView) ctx_.fail(path, "must have exactly one of 'uri' and 'bufferView'");
    if (hasView) {
      index(image, "bufferView", path, "bufferViews");
      return;
    }
    if (!image["uri"].is_string()) ctx_.fail(path + "/uri", "must be a string");
    const std::string uri = image["uri"].get<std::string>();
    if (isSupportedDataUri(uri) && dataUriDecodedSize(uri) == 0) ctx_.fail(path + "/uri", "data: URI without data");
  }

  const LoadContext& ctx_;
  const GltfSource& src_;
  const json& root_;
  FileAccessGuard& guard_;
};

std::string escapePointer(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

bool supportedAt(const std::string& objectPath, const std::string& ext) {
  if (ext == "KHR_lights_punctual")
    return objectPath.empty() || (objectPath.rfind("/nodes/", 0) == 0 && objectPath.find('/', 7) == std::string::npos);
  if (ext == "TWOPASS_scene_medium")
    return objectPath.rfind("/scenes/", 0) == 0 && objectPath.find('/', 8) == std::string::npos;
  const bool isMaterial =
      objectPath.rfind("/materials/", 0) == 0 && objectPath.find('/', 11) == std::string::npos;
  // KHR_materials_specular is judged by the material conversion (it depends on its values),
  // and so are media on materials that are not glass (gltf_media.cpp).
  return isMaterial && (ext == "KHR_materials_emissive_strength" || ext == "KHR_materials_transmission" ||
                        ext == "KHR_materials_ior" || ext == "KHR_materials_specular" ||
                        ext == "KHR_materials_volume" || ext == "KHR_materials_volume_scatter" ||
                        ext == "TWOPASS_materials_medium");
}

}  // namespace

const nlohmann::json* punctualLightsArray(const nlohmann::json& root) {
  auto ext = root.find("extensions");
  if (ext == root.end() || !ext->is_object()) return nullptr;
  auto lp = ext->find("KHR_lights_punctual");
  if (lp == ext->end() || !lp->is_object()) return nullptr;
  auto lights = lp->find("lights");
  return lights == lp->end() ? nullptr : &*lights;
}

void validateDocument(const LoadContext& ctx, const GltfSource& src, FileAccessGuard& guard) {
  Validator(ctx, src, guard).run();
}

void collectUnsupportedFeatures(LoadContext& ctx, const nlohmann::json& root) {
  // Every "extensions" object anywhere outside "extras", walked without recursion.
  std::set<std::string> seenExtensions;
  std::vector<std::pair<const json*, std::string>> stack{{&root, ""}};
  while (!stack.empty()) {
    auto [node, path] = stack.back();
    stack.pop_back();
    if (node->is_array()) {
      for (size_t i = node->size(); i-- > 0;) stack.push_back({&(*node)[i], path + "/" + std::to_string(i)});
      continue;
    }
    if (!node->is_object()) continue;
    for (auto it = node->begin(); it != node->end(); ++it) {
      if (it.key() == "extras") continue;
      const std::string child = path + "/" + escapePointer(it.key());
      if (it.key() == "extensions" && it->is_object()) {
        for (auto ext = it->begin(); ext != it->end(); ++ext) {
          seenExtensions.insert(ext.key());
          if (!supportedAt(path, ext.key()))
            ctx.warnings.add("unsupported extension " + ext.key() + " (ignored)",
                             child + "/" + escapePointer(ext.key()));
        }
      }
      if (it->is_structured()) stack.push_back({&*it, child});
    }
  }
  auto listed = [&](const char* key, auto&& report) {
    auto it = root.find(key);
    if (it == root.end() || !it->is_array()) return;
    for (size_t i = 0; i < it->size(); ++i)
      if ((*it)[i].is_string()) report((*it)[i].template get<std::string>(), "/" + std::string(key) + "/" + std::to_string(i));
  };
  listed("extensionsUsed", [&](const std::string& name, const std::string& path) {
    if (!kSupportedExtensions.count(name) && !seenExtensions.count(name))
      ctx.warnings.add("unsupported extension " + name + " (ignored)", path);
  });
  // Decision (documented in README.md): a required but unsupported extension still loads,
  // with a loud warning; data it makes unreadable fails later with its own error.
  listed("extensionsRequired", [&](const std::string& name, const std::string& path) {
    if (!kSupportedExtensions.count(name))
      ctx.warnings.add("REQUIRED extension " + name + " is NOT supported: the scene may load or render wrongly", path);
  });

  auto forEach = [&](const char* array, auto&& f) {
    auto it = root.find(array);
    if (it == root.end()) return;
    for (size_t i = 0; i < it->size(); ++i) f((*it)[i], jsonPath(array, i));
  };
  forEach("accessors", [&](const json& a, const std::string& p) {
    if (a.contains("sparse")) ctx.warnings.add("sparse accessors (the sparse substitution is ignored)", p + "/sparse");
  });
  forEach("meshes", [&](const json& m, const std::string& p) {
    const json& prims = m["primitives"];
    for (size_t k = 0; k < prims.size(); ++k) {
      const std::string pp = p + "/primitives/" + std::to_string(k);
      if (prims[k].contains("targets")) ctx.warnings.add("morph targets (ignored, base shape used)", pp + "/targets");
      if (prims[k]["attributes"].contains("COLOR_0"))
        ctx.warnings.add("vertex colours (ignored)", pp + "/attributes/COLOR_0");
    }
  });
  forEach("nodes", [&](const json& n, const std::string& p) {
    if (n.contains("skin")) ctx.warnings.add("skins (ignored, meshes use their node transform)", p + "/skin");
  });
}

}  // namespace twopass::gltf_detail
