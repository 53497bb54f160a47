#include "scene/gltf/gltf_materials.h"

#include <cmath>
#include <map>

#include "scene/gltf/gltf_images.h"
#include "scene/gltf/gltf_media.h"

namespace twopass::gltf_detail {
namespace {

using nlohmann::json;

// The thresholds that map glTF's metallic-roughness model onto ours.
constexpr double kMetalThreshold = 0.5;         // metallicFactor >= this: a metal
constexpr double kMirrorMaxRoughness = 0.1;     // roughnessFactor <= this: smooth enough for a mirror
constexpr double kGlassMinTransmission = 0.5;   // transmissionFactor >= this: glass

class MaterialConverter {
 public:
  MaterialConverter(LoadContext& ctx, const tinygltf::Model& model, const json& root, SceneDescription& scene)
      : ctx_(ctx), model_(model), root_(root), scene_(scene) {}

  Material convert(size_t index) {
    const tinygltf::Material& m = model_.materials[index];
    const std::string path = jsonPath("materials", index);
    const std::string named = namedPath(path, m.name);
    const json& jm = root_["materials"][index];
    const json* ext = jm.contains("extensions") && jm["extensions"].is_object() ? &jm["extensions"] : nullptr;
    const tinygltf::PbrMetallicRoughness& pbr = m.pbrMetallicRoughness;

    Material out;
    out.name = m.name.empty() ? path : m.name;
    out.doubleSided = m.doubleSided;
    if (pbr.baseColorFactor.size() != 4) ctx_.fail(path + "/pbrMetallicRoughness/baseColorFactor", "must have 4 numbers");
    out.baseColor = unitColor(pbr.baseColorFactor, path + "/pbrMetallicRoughness/baseColorFactor");
    const double metallic = unitNumber(pbr.metallicFactor, path + "/pbrMetallicRoughness/metallicFactor");
    const double roughness = unitNumber(pbr.roughnessFactor, path + "/pbrMetallicRoughness/roughnessFactor");

    if (pbr.baseColorTexture.index >= 0) {
      const std::string tp = path + "/pbrMetallicRoughness/baseColorTexture";
      if (pbr.baseColorTexture.texCoord != 0)
        ctx_.warnings.add("textures on a TEXCOORD set other than 0 (texture ignored)", tp + "/texCoord");
      else
        out.baseColorTexture = texture(pbr.baseColorTexture.index, tp);
    }
    if (pbr.metallicRoughnessTexture.index >= 0)
      ctx_.warnings.add("metallicRoughnessTexture (ignored)", path + "/pbrMetallicRoughness/metallicRoughnessTexture");
    if (m.normalTexture.index >= 0) ctx_.warnings.add("normalTexture (ignored)", path + "/normalTexture");
    if (m.occlusionTexture.index >= 0) ctx_.warnings.add("occlusionTexture (ignored)", path + "/occlusionTexture");
    if (m.emissiveTexture.index >= 0) ctx_.warnings.add("emissiveTexture (ignored)", path + "/emissiveTexture");
    if (m.alphaMode == "MASK" || m.alphaMode == "BLEND")
      ctx_.warnings.add("alphaMode MASK/BLEND (rendered opaque)", path + "/alphaMode");

    // Emission radiance W/(m^2 sr) = emissiveFactor x KHR_materials_emissive_strength.
    if (!m.emissiveFactor.empty()) {
      if (m.emissiveFactor.size() != 3) ctx_.fail(path + "/emissiveFactor", "must have 3 numbers");
      const double strength = number(ext, "KHR_materials_emissive_strength", "emissiveStrength", 1.0, path);
      const std::string strengthPath = path + "/extensions/KHR_materials_emissive_strength/emissiveStrength";
      if (strength < 0) ctx_.fail(strengthPath, "is negative");
      const Rgb factor = unitColor(m.emissiveFactor, path + "/emissiveFactor");
      out.emission = factor * float(strength);
      // A number past float's range (1e39, or 1e999 which the JSON parser reads as infinity).
      if (!std::isfinite(float(strength))) ctx_.fail(strengthPath, "is not finite (or too large)");
    }

    const double transmission = number(ext, "KHR_materials_transmission", "transmissionFactor", 0.0, path);
    const double ior = number(ext, "KHR_materials_ior", "ior", 1.5, path);
    if (transmission < 0 || transmission > 1)
      ctx_.fail(path + "/extensions/KHR_materials_transmission/transmissionFactor", "must lie in [0,1]");
    if (ext && ext->contains("KHR_materials_transmission") && (*ext)["KHR_materials_transmission"].contains("transmissionTexture"))
      ctx_.warnings.add("transmissionTexture (ignored)",
                        path + "/extensions/KHR_materials_transmission/transmissionTexture");

    if (metallic >= kMetalThreshold) {
      if (roughness <= kMirrorMaxRoughness) {
        out.kind = MaterialKind::Mirror;  // reflectance = base colour
      } else {
        ctx_.warnings.add("rough metals (metallic >= 0.5, roughness > 0.1) rendered as Lambertian with albedo "
                          "baseColor",
                          named);
      }
    } else if (transmission > 0) {
      if (transmission >= kGlassMinTransmission) {
        out.kind = MaterialKind::Dielectric;
        if (!(ior >= 1.0) || !std::isfinite(float(ior)))
          ctx_.fail(path + "/extensions/KHR_materials_ior/ior", "must be a finite number of at least 1 for glass");
        out.ior = float(ior);
        if (roughness > kMirrorMaxRoughness)
          ctx_.warnings.add("rough transmission (roughness > 0.1) rendered as smooth glass", named);
      } else {
        ctx_.warnings.add("partial transmission (transmissionFactor < 0.5) rendered as Lambertian", named);
      }
    }
    checkSpecular(ext, path);
    convertMaterialMedium(ctx_, ext, path, out, scene_);
    return out;
  }

 private:
  // KHR_materials_specular with a black specular colour (Blender's export of a plain diffuse
  // surface) or a zero factor removes the specular layer: consistent with Lambertian.
  void checkSpecular(const json* ext, const std::string& path) {
    if (!ext || !ext->contains("KHR_materials_specular")) return;
    const json& s = (*ext)["KHR_materials_specular"];
    bool consistent = false;
    if (s.is_object()) {
      if (s.contains("specularFactor") && s["specularFactor"].is_number() && s["specularFactor"].get<double>() == 0)
        consistent = true;
      if (s.contains("specularColorFactor") && s["specularColorFactor"].is_array()) {
        bool black = s["specularColorFactor"].size() == 3;
        for (const json& c : s["specularColorFactor"]) black = black && c.is_number() && c.get<double>() == 0;
        consistent = consistent || black;
      }
    }
    if (!consistent)
      ctx_.warnings.add("KHR_materials_specular with a non-black specular colour (ignored)",
                        path + "/extensions/KHR_materials_specular");
  }

  double number(const json* ext, const char* extension, const char* key, double fallback, const std::string& path) {
    if (!ext || !ext->contains(extension)) return fallback;
    const json& e = (*ext)[extension];
    const std::string p = path + "/extensions/" + extension;
    if (!e.is_object()) ctx_.fail(p, "must be an object");
    if (!e.contains(key)) return fallback;
    if (!e[key].is_number()) ctx_.fail(p + "/" + key, "must be a number");
    return e[key].get<double>();
  }

  double unitNumber(double v, const std::string& path) {
    if (!std::isfinite(v) || v < 0 || v > 1) ctx_.fail(path, std::to_string(v) + " is not in [0,1]");
    return v;
  }

  Rgb unitColor(const std::vector<double>& v, const std::string& path) {
    for (double c : {v[0], v[1], v[2]}) unitNumber(c, path);
    return {float(v[0]), float(v[1]), float(v[2])};
  }

  int texture(int textureIndex, const std::string& usage) {
    if (size_t(textureIndex) >= model_.textures.size()) ctx_.fail(usage + "/index", "out of range");
    const tinygltf::Texture& t = model_.textures[size_t(textureIndex)];
    const std::string tpath = jsonPath("textures", size_t(textureIndex));
    if (t.source < 0) {
      ctx_.warnings.add("textures without a core source image (texture ignored)", tpath);
      return -1;
    }
    const auto key = std::make_pair(t.source, t.sampler);
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    Texture tex = decodeSrgbImage(ctx_, model_.images.at(size_t(t.source)), size_t(t.source));
    if (t.sampler >= 0) {
      const tinygltf::Sampler& s = model_.samplers.at(size_t(t.sampler));
      tex.wrapS = wrap(s.wrapS);
      tex.wrapT = wrap(s.wrapT);
      tex.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    scene_.textures.push_back(std::move(tex));
    const int index = int(scene_.textures.size() - 1);
    cache_[key] = index;
    return index;
  }

  static TextureWrap wrap(int mode) {
    if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureWrap::ClampToEdge;
    if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureWrap::MirroredRepeat;
    return TextureWrap::Repeat;
  }

  LoadContext& ctx_;
  const tinygltf::Model& model_;
  const json& root_;
  SceneDescription& scene_;
  std::map<std::pair<int, int>, int> cache_;  // (image, sampler) -> scene texture
};

}  // namespace

void convertMaterials(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root,
                      SceneDescription& scene) {
  MaterialConverter converter(ctx, model, root, scene);
  for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(converter.convert(i));
}

uint32_t defaultMaterialIndex(SceneDescription& scene, size_t gltfMaterialCount) {
  if (scene.materials.size() == gltfMaterialCount) {
    Material m;  // glTF's default is metallic 1, roughness 1; the issue asks for white diffuse
    m.name = "default";
    m.baseColor = Rgb(1.0f);
    scene.materials.push_back(m);
  }
  return uint32_t(gltfMaterialCount);
}

}  // namespace twopass::gltf_detail
