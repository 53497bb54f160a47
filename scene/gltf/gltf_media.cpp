#include "scene/gltf/gltf_media.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <tuple>
#include <unordered_map>

#include "core/rng.h"

namespace twopass::gltf_detail {
namespace {

using nlohmann::json;

const char* const kVolume = "KHR_materials_volume";
const char* const kScatter = "KHR_materials_volume_scatter";
const char* const kMaterialMedium = "TWOPASS_materials_medium";
const char* const kSceneMedium = "TWOPASS_scene_medium";

// A zero attenuationColor channel means infinite extinction; clamped to this (transmittance
// 1e-6 over attenuationDistance) so that every coefficient stays finite.
constexpr double kMinAttenuationColor = 1e-6;

// Kulla & Conty 2017: rho_ss = 1 - (kA + kB A - sqrt(kC + kD A + kE A^2))^2.
constexpr double kA = 4.09712, kB = 4.20863, kC = 9.59217, kD = 41.6808, kE = 17.7126;

std::string show(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

bool isCoefficient(double v) { return std::isfinite(v) && v >= 0; }
bool isUnit(double v) { return v >= 0 && v <= 1; }

// The members of one extension object, each failure naming its JSON pointer.
class Reader {
 public:
  Reader(const LoadContext& ctx, const json& object, std::string path)
      : ctx_(ctx), object_(object), path_(std::move(path)) {
    if (!object_.is_object()) ctx_.fail(path_, "must be an object");
  }
  const std::string& path() const { return path_; }
  bool has(const char* key) const { return object_.contains(key); }
  std::string at(const char* key) const { return path_ + "/" + key; }

  double number(const char* key, double fallback) const {
    if (!has(key)) return fallback;
    if (!object_[key].is_number()) ctx_.fail(at(key), "must be a number");
    return object_[key].get<double>();
  }
  // Three numbers, each passing `ok` (else "<value> <requirement>").
  Rgb triple(const char* key, Rgb fallback, bool (*ok)(double), const char* requirement) const {
    if (!has(key)) return fallback;
    const json& v = object_[key];
    if (!v.is_array() || v.size() != 3) ctx_.fail(at(key), "must be an array of 3 numbers");
    Rgb out;
    for (int c = 0; c < 3; ++c) {
      const std::string p = at(key) + "/" + std::to_string(c);
      if (!v[size_t(c)].is_number()) ctx_.fail(p, "must be a number");
      const double d = v[size_t(c)].get<double>();
      if (!ok(d)) ctx_.fail(p, show(d) + " " + requirement);
      out[c] = float(d);
      if (!std::isfinite(out[c])) ctx_.fail(p, show(d) + " is too large");
    }
    return out;
  }
  // A Henyey-Greenstein g: |g| = 1 is a delta, not a density.
  float anisotropy(const char* key) const {
    const double g = number(key, 0.0);
    if (!(g > -1 && g < 1)) ctx_.fail(at(key), show(g) + " must lie in (-1, 1)");
    return float(g);
  }
  // The project's own extensions refuse unknown members: a misspelt key would silently
  // become a zero coefficient.
  void onlyKeys(std::initializer_list<const char*> keys) const {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
      bool known = it.key() == "extensions" || it.key() == "extras";
      std::string expected;
      for (const char* k : keys) {
        known = known || it.key() == k;
        expected += (expected.empty() ? "" : ", ") + std::string(k);
      }
      if (!known) ctx_.fail(at(it.key().c_str()), "unknown member (expected " + expected + ")");
    }
  }

 private:
  const LoadContext& ctx_;
  const json& object_;
  std::string path_;
};

// TWOPASS_materials_medium / TWOPASS_scene_medium: the coefficients as given.
HomogeneousMedium exactMedium(const LoadContext& ctx, const json& object, const std::string& path) {
  const Reader r(ctx, object, path);
  r.onlyKeys({"sigmaA", "sigmaS", "g"});
  HomogeneousMedium m;
  m.sigmaA = r.triple("sigmaA", Rgb(0.0f), isCoefficient, "must be a finite number >= 0 (1/m)");
  m.sigmaS = r.triple("sigmaS", Rgb(0.0f), isCoefficient, "must be a finite number >= 0 (1/m)");
  m.g = r.anisotropy("g");
  return m;
}

struct Scattering {
  Rgb singleScatterAlbedo{0.0f};
  float g = 0;
};

// KHR_materials_volume_scatter. Drafts name the colour multiscatterColor (README and schema)
// or multiscatterColorFactor (later revisions); either is read.
Scattering volumeScatter(LoadContext& ctx, const json& object, const std::string& path) {
  const Reader r(ctx, object, path);
  if (r.has("multiscatterColor") && r.has("multiscatterColorFactor"))
    ctx.fail(r.at("multiscatterColorFactor"), "give either multiscatterColor or multiscatterColorFactor");
  const char* key = r.has("multiscatterColorFactor") ? "multiscatterColorFactor" : "multiscatterColor";
  const Rgb multiscatter = r.triple(key, Rgb(0.0f), isUnit, "is not in [0,1]");
  if (r.has("multiscatterColorTexture"))
    ctx.warnings.add("multiscatterColorTexture (ignored: a volume has one colour)", r.at("multiscatterColorTexture"));
  Scattering s;
  for (int c = 0; c < 3; ++c) s.singleScatterAlbedo[c] = float(singleScatterAlbedo(multiscatter[c]));
  s.g = r.anisotropy("scatterAnisotropy");
  return s;
}

// KHR_materials_volume (+ KHR_materials_volume_scatter): sigma_t = ln(1/c)/d per channel;
// without scattering it is all absorption, with it split by the single-scatter albedo (the
// draft's reading). Nothing for a thin-walled material (thicknessFactor 0).
std::optional<HomogeneousMedium> khrMedium(LoadContext& ctx, const json& ext, const std::string& extPath) {
  const Reader volume(ctx, ext[kVolume], extPath + kVolume);
  const double thickness = volume.number("thicknessFactor", 0.0);
  if (!isCoefficient(thickness)) ctx.fail(volume.at("thicknessFactor"), show(thickness) + " must be >= 0");
  if (volume.has("thicknessTexture"))
    ctx.warnings.add("thicknessTexture (ignored: a closed mesh needs no thickness)", volume.at("thicknessTexture"));
  const double distance = volume.number("attenuationDistance", INFINITY);
  if (!(distance > 0)) ctx.fail(volume.at("attenuationDistance"), show(distance) + " must be > 0 (metres)");
  const Rgb colour = volume.triple("attenuationColor", Rgb(1.0f), isUnit, "is not in [0,1]");
  const bool scatters = ext.contains(kScatter);
  const Scattering scattering = scatters ? volumeScatter(ctx, ext[kScatter], extPath + kScatter) : Scattering{};
  if (thickness == 0) {
    if (volume.has("attenuationDistance") || volume.has("attenuationColor") || scatters)
      ctx.warnings.add("KHR_materials_volume with thicknessFactor 0 (thin-walled: no medium)", volume.path());
    return std::nullopt;
  }
  HomogeneousMedium m;
  for (int c = 0; c < 3; ++c) {
    if (colour[c] < kMinAttenuationColor)
      ctx.warnings.add("attenuationColor channels below 1e-6 (clamped to 1e-6)", volume.at("attenuationColor"));
    const double clamped = std::max(double(colour[c]), kMinAttenuationColor);
    const double sigmaT = std::isinf(distance) ? 0.0 : std::log(1.0 / clamped) / distance;
    m.sigmaS[c] = float(sigmaT * scattering.singleScatterAlbedo[c]);
    m.sigmaA[c] = float(sigmaT * (1.0 - scattering.singleScatterAlbedo[c]));
    if (!std::isfinite(m.sigmaS[c]) || !std::isfinite(m.sigmaA[c]))
      ctx.fail(volume.at("attenuationDistance"), show(distance) + " is too small (coefficients overflow)");
  }
  m.g = scattering.g;
  return m;
}

uint32_t addMedium(HomogeneousMedium medium, SceneDescription& scene) {
  scene.media.push_back(std::move(medium));
  return uint32_t(scene.media.size() - 1);
}

// Exact position bits (with -0 made +0): glTF splits vertices at seams by copying them.
struct WeldKey {
  uint32_t x, y, z;
  bool operator==(const WeldKey&) const = default;
};
struct WeldHash {
  size_t operator()(const WeldKey& k) const { return size_t(mix64(mix64(uint64_t(k.x) << 32 | k.y) ^ k.z)); }
};
uint32_t bits(float f) {
  f += 0.0f;
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

std::string count(size_t n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

// One mesh's triangles of one material: closed, consistently oriented, outward.
void checkClosed(const LoadContext& ctx, const SceneDescription& scene, const std::vector<uint32_t>& triangles,
                 const std::string& meshPath, const std::string& materialName) {
  const TriangleGeometry& g = scene.geometry;
  std::unordered_map<WeldKey, uint32_t, WeldHash> ids;
  struct EdgeUse {
    uint32_t forward = 0, backward = 0;  // lower -> higher welded id, and back
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  const Vec3 origin = g.positions[g.indices[3 * size_t(triangles[0])]];
  double volume = 0;
  Bounds3 bounds;
  for (uint32_t t : triangles) {
    uint32_t v[3];
    double p[3][3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 q = g.positions[g.indices[3 * size_t(t) + size_t(k)]];
      bounds.extend(q);
      v[k] = ids.try_emplace(WeldKey{bits(q.x), bits(q.y), bits(q.z)}, uint32_t(ids.size())).first->second;
      for (int a = 0; a < 3; ++a) p[k][a] = double(q[a]) - double(origin[a]);  // near the mesh: less cancellation
    }
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = v[k], b = v[(k + 1) % 3];
      EdgeUse& e = edges[uint64_t(std::min(a, b)) << 32 | std::max(a, b)];
      (a < b ? e.forward : e.backward) += 1;
    }
    volume += (p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) - p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
               p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0])) /
              6.0;
  }
  size_t open = 0, flipped = 0, crowded = 0;
  for (const auto& [key, e] : edges) {
    const uint32_t uses = e.forward + e.backward;
    open += uses == 1;
    flipped += uses == 2 && e.forward != 1;
    crowded += uses > 2;
  }
  const std::string what = "the volume of material '" + materialName + "'";
  if (open || flipped || crowded) {
    std::string why;
    auto part = [&](size_t n, const std::string& text) {
      if (n) why += (why.empty() ? "" : ", ") + text;
    };
    part(open, count(open, "open edge"));
    part(flipped, count(flipped, "edge") + " whose two triangles disagree in orientation");
    part(crowded, count(crowded, "edge") + " shared by more than two triangles");
    ctx.fail(meshPath, what + " is not closed: " + why);
  }
  const double size = length(bounds.diagonal());
  if (volume < 0)
    ctx.fail(meshPath, what + " faces inwards (its triangles are clockwise seen from outside; signed volume " +
                           show(volume) + " m^3)");
  if (!(volume > 1e-9 * size * size * size))
    ctx.fail(meshPath, what + " encloses no volume (signed volume " + show(volume) + " m^3)");
}

}  // namespace

double singleScatterAlbedo(double multiscatter) {
  // The fit gives 5.7e-6 at 0 and misses 1 by 3e-11: the ends are made exact so that a black
  // multiscatter colour means no scattering (the draft's default) and white no absorption.
  if (!(multiscatter > 0)) return 0;
  if (multiscatter >= 1) return 1;
  const double u = kA + kB * multiscatter - std::sqrt(kC + kD * multiscatter + kE * multiscatter * multiscatter);
  return std::clamp(1.0 - u * u, 0.0, 1.0);
}

double multiscatterAlbedo(double singleScatter) {
  if (!(singleScatter > 0)) return 0;
  if (singleScatter >= 1) return 1;
  // sqrt(kC + kD A + kE A^2) = b + kB A with b = kA - sqrt(1 - rho_ss): squared, a quadratic
  // whose A^2 coefficient (kE - kB^2 = 3.4e-5) nearly vanishes, so the root near -C/B is
  // taken in the cancellation-free form 2C / (-B -+ sqrt(B^2 - 4aC)).
  const double b = kA - std::sqrt(1.0 - singleScatter);
  const double a = kE - kB * kB, B = kD - 2 * kB * b, C = kC - b * b;
  const double root = -2 * C / (B + std::copysign(std::sqrt(std::max(B * B - 4 * a * C, 0.0)), B));
  return std::clamp(root, 0.0, 1.0);
}

void convertMaterialMedium(LoadContext& ctx, const json* ext, const std::string& path, Material& material,
                           SceneDescription& scene) {
  if (!ext) return;
  const std::string extPath = path + "/extensions/";
  std::optional<HomogeneousMedium> medium;
  if (ext->contains(kVolume)) {
    medium = khrMedium(ctx, *ext, extPath);
  } else if (ext->contains(kScatter)) {
    volumeScatter(ctx, (*ext)[kScatter], extPath + kScatter);  // still validated
    ctx.warnings.add("KHR_materials_volume_scatter without KHR_materials_volume (ignored: no extinction given)",
                     extPath + kScatter);
  }
  // Where both are given, the project's own extension states the coefficients exactly.
  if (ext->contains(kMaterialMedium)) medium = exactMedium(ctx, (*ext)[kMaterialMedium], extPath + kMaterialMedium);
  if (!medium) return;
  const std::string where = namedPath(path, material.name == path ? "" : material.name);
  if (material.kind != MaterialKind::Dielectric) {
    ctx.warnings.add("media inside materials that are not glass (ignored: light never enters)", where);
    return;
  }
  medium->name = material.name;
  material.interiorMedium = addMedium(std::move(*medium), scene);
}

void convertSceneMedium(LoadContext& ctx, const tinygltf::Model& model, const json& root, SceneDescription& scene) {
  if (model.scenes.empty()) return;  // every root node is loaded: there is no scene object to hold one
  const size_t s = model.defaultScene >= 0 ? size_t(model.defaultScene) : 0;
  const json& gltfScene = root.at("scenes").at(s);
  const auto ext = gltfScene.find("extensions");
  if (ext == gltfScene.end() || !ext->is_object() || !ext->contains(kSceneMedium)) return;
  const std::string path = jsonPath("scenes", s) + "/extensions/" + kSceneMedium;
  HomogeneousMedium medium = exactMedium(ctx, (*ext)[kSceneMedium], path);
  medium.name = "scene";
  scene.sceneMedium = addMedium(std::move(medium), scene);
}

void checkMediumVolumes(const LoadContext& ctx, const tinygltf::Model& model, const SceneDescription& scene) {
  if (scene.media.empty()) return;
  // (node, mesh, material) -> triangles: a mesh's primitives of one material are one surface.
  std::map<std::tuple<size_t, size_t, uint32_t>, std::vector<uint32_t>> groups;
  const TriangleGeometry& g = scene.geometry;
  for (const SceneObject& o : scene.objects) {
    size_t node = 0, mesh = 0;
    if (std::sscanf(o.jsonPath.c_str(), "/nodes/%zu -> /meshes/%zu", &node, &mesh) != 2) continue;
    for (uint32_t t = o.firstTriangle; t < o.firstTriangle + o.triangleCount; ++t) {
      const uint32_t material = g.materialIds[t];
      if (scene.materials[material].interiorMedium != kVacuum) groups[{node, mesh, material}].push_back(t);
    }
  }
  std::set<std::pair<size_t, uint32_t>> checked;  // a mesh instanced by many nodes is checked once
  for (const auto& [key, triangles] : groups) {
    const auto [node, mesh, material] = key;
    if (!checked.insert({mesh, material}).second) continue;
    const std::string& name = model.meshes.at(mesh).name;
    const std::string meshPath = jsonPath("meshes", mesh) + (name.empty() ? "" : " (\"" + name + "\")");
    checkClosed(ctx, scene, triangles, meshPath, scene.materials[material].name);
  }
}

}  // namespace twopass::gltf_detail
