#include "scene/gltf/gltf_animation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "scene/gltf/gltf_accessors.h"
#include "scene/gltf/gltf_nodes.h"

namespace twopass::gltf_detail {
namespace {

constexpr const char* kStaticWarning =
    "animated geometry, lights or materials (the scene is rendered static, at rest; only cameras move)";

enum Property { kTranslation, kRotation, kScale, kPropertyCount };

std::optional<Property> propertyNamed(const std::string& path) {
  if (path == "translation") return kTranslation;
  if (path == "rotation") return kRotation;
  if (path == "scale") return kScale;
  return std::nullopt;
}

std::string samplerPath(size_t animation, size_t sampler) {
  return jsonPath("animations", animation) + "/samplers/" + std::to_string(sampler);
}

KeyTrack readTrack(const LoadContext& ctx, const tinygltf::Model& model, size_t animation, size_t samplerIndex,
                   Property property) {
  const tinygltf::AnimationSampler& sampler = model.animations[animation].samplers[samplerIndex];
  const std::string path = samplerPath(animation, samplerIndex);
  KeyTrack track;
  track.components = property == kRotation ? 4 : 3;
  if (sampler.interpolation == "LINEAR") track.interpolation = KeyInterpolation::Linear;
  else if (sampler.interpolation == "STEP") track.interpolation = KeyInterpolation::Step;
  else if (sampler.interpolation == "CUBICSPLINE") track.interpolation = KeyInterpolation::CubicSpline;
  else ctx.fail(path + "/interpolation", "must be LINEAR, STEP or CUBICSPLINE, not '" + sampler.interpolation + "'");

  const AccessorView input = viewAccessor(ctx, model, sampler.input, AccessorUse::KeyTimes, path + "/input");
  const std::string inputPath = jsonPath("accessors", input.accessor);
  if (input.count == 0) ctx.fail(inputPath, "holds no keyframe times (input of " + path + ")");
  for (size_t k = 0; k < input.count; ++k) {
    const double t = readComponent(input, k, 0);
    if (!std::isfinite(t)) ctx.fail(inputPath, "keyframe time " + std::to_string(k) + " is not finite (input of " + path + ")");
    if (k > 0 && !(t > track.times.back()))
      ctx.fail(inputPath, "keyframe times must increase strictly, but time " + std::to_string(k) + " (" +
                              std::to_string(t) + " s) does not exceed time " + std::to_string(k - 1) + " (" +
                              std::to_string(track.times.back()) + " s) (input of " + path + ")");
    track.times.push_back(t);
  }

  const AccessorUse use = property == kRotation ? AccessorUse::KeyRotation : AccessorUse::KeyVec3;
  const AccessorView output = viewAccessor(ctx, model, sampler.output, use, path + "/output");
  const std::string outputPath = jsonPath("accessors", output.accessor);
  const bool cubic = track.interpolation == KeyInterpolation::CubicSpline;
  const size_t expected = input.count * (cubic ? 3 : 1);
  if (output.count != expected)
    ctx.fail(path, "output " + outputPath + " holds " + std::to_string(output.count) + " elements, expected " +
                       std::to_string(expected) + " for the " + std::to_string(input.count) + " keyframes of input " +
                       inputPath + (cubic ? " (CUBICSPLINE: in-tangent, value and out-tangent per keyframe)" : ""));
  for (size_t e = 0; e < output.count; ++e) {
    double value[4] = {0, 0, 0, 0};
    for (int c = 0; c < track.components; ++c) {
      value[c] = readComponent(output, e, c);
      if (!std::isfinite(value[c]))
        ctx.fail(outputPath, "element " + std::to_string(e) + " is not finite (output of " + path + ")");
    }
    // A rotation key (not a tangent) is a unit quaternion; writers round it.
    if (property == kRotation && (!cubic || e % 3 == 1)) {
      const double len = std::sqrt(value[0] * value[0] + value[1] * value[1] + value[2] * value[2] + value[3] * value[3]);
      if (!(len > 0))
        ctx.fail(outputPath, "element " + std::to_string(e) + " is a rotation of zero length (output of " + path + ")");
      for (double& v : value) v /= len;
    }
    track.values.insert(track.values.end(), value, value + track.components);
  }
  return track;
}

}  // namespace

void addCameraPaths(LoadContext& ctx, const tinygltf::Model& model, const std::vector<int>& sceneOrder,
                    const std::vector<int>& cameraNodes, SceneDescription& scene) {
  const size_t n = model.nodes.size();
  std::vector<int> parent(n, -1);  // the hierarchy was checked by traverseDefaultScene
  for (size_t p = 0; p < n; ++p)
    for (int c : model.nodes[p].children) parent[size_t(c)] = int(p);
  std::vector<bool> inScene(n, false), cameraChain(n, false), content(n, false);
  for (int v : sceneOrder) inScene[size_t(v)] = true;
  for (int v : cameraNodes)
    for (int u = v; u >= 0; u = parent[size_t(u)]) cameraChain[size_t(u)] = true;
  // Whether a node or one below it holds a mesh or a light (children follow parents in order).
  for (size_t k = sceneOrder.size(); k-- > 0;) {
    const size_t v = size_t(sceneOrder[k]);
    content[v] = content[v] || model.nodes[v].mesh >= 0 || model.nodes[v].extensions.count("KHR_lights_punctual") > 0;
    if (parent[v] >= 0 && content[v]) content[size_t(parent[v])] = true;
  }

  // Per node and property: the track and the channel that gave it.
  std::vector<std::array<std::optional<KeyTrack>, kPropertyCount>> tracks(n);
  std::vector<std::array<std::string, kPropertyCount>> givenBy(n);
  for (size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& animation = model.animations[a];
    for (size_t c = 0; c < animation.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = animation.channels[c];
      const std::string path = jsonPath("animations", a) + "/channels/" + std::to_string(c);
      if (channel.sampler < 0 || size_t(channel.sampler) >= animation.samplers.size())
        ctx.fail(path + "/sampler", "is not an index into " + jsonPath("animations", a) + "/samplers");
      const int node = channel.target_node;
      if (node < 0) {  // e.g. KHR_animation_pointer: a material's or a light's property
        ctx.warnings.add(kStaticWarning, path);
        continue;
      }
      if (size_t(node) >= n) ctx.fail(path + "/target/node", "is not an index into /nodes");
      if (!inScene[size_t(node)]) continue;  // not rendered
      const std::optional<Property> property = propertyNamed(channel.target_path);
      if (!property || content[size_t(node)]) ctx.warnings.add(kStaticWarning, path);  // morph weights, meshes, lights
      if (!property || !cameraChain[size_t(node)]) continue;
      const std::string nodePath = jsonPath("nodes", size_t(node));
      if (model.nodes[size_t(node)].matrix.size() == 16)
        ctx.fail(path, "animates " + nodePath + ", which is given by a matrix (glTF animates only TRS nodes)");
      std::string& first = givenBy[size_t(node)][*property];
      if (!first.empty())
        ctx.fail(path, "animates the " + channel.target_path + " of " + nodePath + ", which " + first + " animates already");
      first = path;
      tracks[size_t(node)][*property] = readTrack(ctx, model, a, size_t(channel.sampler), *property);
    }
  }

  for (const int camera : cameraNodes) {
    std::vector<int> chain;  // root first
    for (int u = camera; u >= 0; u = parent[size_t(u)]) chain.insert(chain.begin(), u);
    CameraPath cameraPath;
    bool first = true;
    for (const int v : chain) {
      const tinygltf::Node& node = model.nodes[size_t(v)];
      NodeMotion motion;
      motion.fixedMatrix = node.matrix.size() == 16;
      if (motion.fixedMatrix) motion.matrix = localTransform(ctx, node, size_t(v));
      if (node.translation.size() == 3) std::copy_n(node.translation.begin(), 3, motion.translation);
      if (node.rotation.size() == 4) std::copy_n(node.rotation.begin(), 4, motion.rotation);
      if (node.scale.size() == 3) std::copy_n(node.scale.begin(), 3, motion.scale);
      motion.translationKeys = tracks[size_t(v)][kTranslation];
      motion.rotationKeys = tracks[size_t(v)][kRotation];
      motion.scaleKeys = tracks[size_t(v)][kScale];
      for (const auto& track : tracks[size_t(v)]) {
        if (!track) continue;
        cameraPath.firstKeySeconds = first ? track->times.front() : std::min(cameraPath.firstKeySeconds, track->times.front());
        cameraPath.lastKeySeconds = first ? track->times.back() : std::max(cameraPath.lastKeySeconds, track->times.back());
        first = false;
      }
      cameraPath.chain.push_back(std::move(motion));
    }
    if (first) cameraPath.chain.clear();  // no key on the chain: the camera stands still
    scene.cameraPaths.push_back(std::move(cameraPath));
  }
}

}  // namespace twopass::gltf_detail
