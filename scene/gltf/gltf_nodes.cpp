#include "scene/gltf/gltf_nodes.h"

#include <algorithm>
#include <cmath>

#include "scene/camera_path.h"

namespace twopass::gltf_detail {
namespace {

bool allFinite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

Vec3 unitOrZero(Vec3 v) {
  const float len = length(v);
  return std::isfinite(len) && len > 0 ? v / len : Vec3(0.0f);
}

std::string lightPath(int light) { return "/extensions/KHR_lights_punctual/lights/" + std::to_string(light); }

}  // namespace

Mat4d localTransform(const LoadContext& ctx, const tinygltf::Node& node, size_t index) {
  const std::string path = jsonPath("nodes", index);
  if (node.matrix.size() == 16) {
    Mat4d m;
    if (!allFinite(node.matrix)) ctx.fail(path + "/matrix", "is not finite");
    for (int i = 0; i < 16; ++i) m.m[i] = node.matrix[size_t(i)];  // both column-major
    return m;
  }
  const auto& t = node.translation;
  const auto& r = node.rotation;
  const auto& s = node.scale;
  if (!allFinite(t) || !allFinite(r) || !allFinite(s)) ctx.fail(path, "translation/rotation/scale is not finite");
  double translation[3] = {0, 0, 0}, rotation[4] = {0, 0, 0, 1}, scale[3] = {1, 1, 1};
  if (r.size() == 4) {
    const double len = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
    if (!(len > 0)) ctx.fail(path + "/rotation", "is not a unit quaternion (zero length)");
    if (!std::isfinite(len)) ctx.fail(path + "/rotation", "is not a unit quaternion (too long to normalise)");
    std::copy_n(r.begin(), 4, rotation);
  }
  if (t.size() == 3) std::copy_n(t.begin(), 3, translation);
  if (s.size() == 3) std::copy_n(s.begin(), 3, scale);
  return trsMatrix(translation, rotation, scale);
}

NodeTraversal traverseDefaultScene(const LoadContext& ctx, const tinygltf::Model& model) {
  const size_t n = model.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t p = 0; p < n; ++p)
    for (int c : model.nodes[p].children) {
      if (c < 0 || size_t(c) >= n) ctx.fail(jsonPath("nodes", p) + "/children", "index out of range");
      if (parent[size_t(c)] >= 0)
        ctx.fail(jsonPath("nodes", size_t(c)), "is a child of both /nodes/" + std::to_string(parent[size_t(c)]) +
                                                   " and /nodes/" + std::to_string(p) +
                                                   " (a node may have only one parent)");
      parent[size_t(c)] = int(p);
    }
  // With one parent per node, a cycle is a parent chain that returns to itself.
  std::vector<uint8_t> state(n, 0);  // 0 unvisited, 1 on the current chain, 2 known acyclic
  for (size_t start = 0; start < n; ++start) {
    std::vector<int> chain;
    int v = int(start);
    while (v >= 0 && state[size_t(v)] == 0) {
      state[size_t(v)] = 1;
      chain.push_back(v);
      v = parent[size_t(v)];
    }
    if (v >= 0 && state[size_t(v)] == 1) {
      std::string cycle = std::to_string(v);  // parent -> child order
      for (int u = parent[size_t(v)]; u != v; u = parent[size_t(u)]) cycle = std::to_string(u) + " -> " + cycle;
      ctx.fail(jsonPath("nodes", size_t(v)),
               "cycle in the node hierarchy (children: " + std::to_string(v) + " -> " + cycle + ")");
    }
    for (int u : chain) state[size_t(u)] = 2;
  }

  std::vector<int> roots;
  std::string rootsPath;
  if (model.defaultScene >= 0 || !model.scenes.empty()) {
    const size_t s = model.defaultScene >= 0 ? size_t(model.defaultScene) : 0;
    if (s >= model.scenes.size()) ctx.fail("/scene", "out of range");
    roots = model.scenes[s].nodes;
    rootsPath = jsonPath("scenes", s) + "/nodes";
  } else {
    for (size_t i = 0; i < n; ++i)
      if (parent[i] < 0) roots.push_back(int(i));
  }
  NodeTraversal out;
  out.world.resize(n);
  std::vector<bool> seen(n, false);
  std::vector<int> stack;
  for (size_t k = roots.size(); k-- > 0;) {
    const int r = roots[k];
    if (r < 0 || size_t(r) >= n) ctx.fail(rootsPath + "/" + std::to_string(k), "index out of range");
    if (parent[size_t(r)] >= 0)
      ctx.fail(rootsPath + "/" + std::to_string(k), "node " + std::to_string(r) + " is not a root (child of /nodes/" +
                                                         std::to_string(parent[size_t(r)]) + ")");
    if (seen[size_t(r)]) ctx.fail(rootsPath + "/" + std::to_string(k), "node " + std::to_string(r) + " listed twice");
    seen[size_t(r)] = true;
    stack.push_back(r);
  }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    const tinygltf::Node& node = model.nodes[size_t(v)];
    const Mat4d local = localTransform(ctx, node, size_t(v));
    out.world[size_t(v)] = parent[size_t(v)] >= 0 ? out.world[size_t(parent[size_t(v)])] * local : local;
    out.order.push_back(v);
    for (size_t c = node.children.size(); c-- > 0;) stack.push_back(node.children[c]);
  }
  return out;
}

std::vector<int> addCameras(LoadContext& ctx, const tinygltf::Model& model, const NodeTraversal& nodes,
                            SceneDescription& scene) {
  std::vector<int> cameraNodes;
  for (int v : nodes.order) {
    const tinygltf::Node& node = model.nodes[size_t(v)];
    if (node.camera < 0) continue;
    const tinygltf::Camera& cam = model.cameras.at(size_t(node.camera));
    const std::string path = jsonPath("cameras", size_t(node.camera));
    if (cam.type == "orthographic") {
      ctx.warnings.add("orthographic cameras (skipped)", namedPath(path, cam.name));
      continue;
    }
    if (cam.type != "perspective") {
      ctx.warnings.add("cameras of unknown type (skipped)", namedPath(path, cam.name));
      continue;
    }
    const double yfov = cam.perspective.yfov, aspect = cam.perspective.aspectRatio;
    if (!(yfov > 0 && yfov < kPi)) ctx.fail(path + "/perspective/yfov", "must lie in (0, pi)");
    if (!(aspect >= 0 && std::isfinite(float(aspect))))
      ctx.fail(path + "/perspective/aspectRatio", "must be a finite positive number");
    Camera lens;
    lens.name = !cam.name.empty() ? cam.name : !node.name.empty() ? node.name : path;
    lens.yfov = float(yfov);
    lens.aspectRatio = float(aspect);
    const std::optional<Camera> c = placeCamera(lens, nodes.world[size_t(v)]);
    if (!c) ctx.fail(jsonPath("nodes", size_t(v)), "the camera's world transform is degenerate");
    cameraNodes.push_back(v);
    scene.cameras.push_back(*c);
  }
  return cameraNodes;
}

// KHR_lights_punctual in radiometric units, following Blender's glTF importer:
// point and spot intensity [W/sr] = candela / 683 (x colour); directional irradiance
// [W/m^2] = lux / 683 (x colour). 683 lm/W is the luminous efficacy at 555 nm.
void addLights(LoadContext& ctx, const tinygltf::Model& model, const nlohmann::json& root, const NodeTraversal& nodes,
               SceneDescription& scene) {
  constexpr double kLumensPerWatt = 683.0;
  for (int v : nodes.order) {
    const nlohmann::json& jn = root["nodes"][size_t(v)];
    if (!jn.contains("extensions") || !jn["extensions"].contains("KHR_lights_punctual")) continue;
    const int index = jn["extensions"]["KHR_lights_punctual"]["light"].get<int>();
    const tinygltf::Light& light = model.lights.at(size_t(index));
    const std::string path = lightPath(index);
    PunctualLight out;
    if (light.type == "point") out.kind = PunctualKind::Point;
    else if (light.type == "spot") out.kind = PunctualKind::Spot;
    else if (light.type == "directional") out.kind = PunctualKind::Directional;
    else {
      ctx.warnings.add("lights of unknown type (skipped)", path);
      continue;
    }
    Rgb color(1.0f);
    if (!light.color.empty()) {
      if (light.color.size() != 3 || !allFinite(light.color)) ctx.fail(path + "/color", "must be 3 finite numbers");
      color = Rgb(float(light.color[0]), float(light.color[1]), float(light.color[2]));
      if (!isFinite(color)) ctx.fail(path + "/color", "must be 3 finite numbers");
      if (color.x < 0 || color.y < 0 || color.z < 0) ctx.fail(path + "/color", "is negative");
    }
    if (!(light.intensity >= 0 && std::isfinite(light.intensity)))
      ctx.fail(path + "/intensity", "must be a non-negative number");
    if (light.range > 0) ctx.warnings.add("light range (ignored: inverse-square falloff everywhere)", path + "/range");
    if (out.kind == PunctualKind::Spot) {
      double inner = light.spot.innerConeAngle, outer = light.spot.outerConeAngle;
      if (!(outer > 0 && std::isfinite(outer)) || !(inner >= 0 && std::isfinite(inner)))
        ctx.fail(path + "/spot", "cone angles must be finite, outerConeAngle > 0, innerConeAngle >= 0");
      outer = std::min(outer, double(kPi) / 2);
      inner = std::min(inner, outer);
      out.innerConeAngle = float(inner);
      out.outerConeAngle = float(outer);
    }
    const Mat4d& w = nodes.world[size_t(v)];
    out.name = !light.name.empty() ? light.name : !model.nodes[size_t(v)].name.empty() ? model.nodes[size_t(v)].name
                                                                                       : path;
    out.position = w.transformPoint(Vec3(0.0f));
    out.direction = unitOrZero(w.transformVector(Vec3(0, 0, -1)));  // lights shine along -Z of their node
    if (!isFinite(out.position) || (out.kind != PunctualKind::Point && isBlack(out.direction)))
      ctx.fail(jsonPath("nodes", size_t(v)), "the light's world transform is degenerate");
    out.intensity = color * float(light.intensity / kLumensPerWatt);
    if (!isFinite(out.intensity))  // finite in the file but past float's range
      ctx.fail(path + "/intensity", "is too large (times the colour, past the largest float)");
    scene.lights.push_back(out);
  }
}

}  // namespace twopass::gltf_detail
