#include "cli/render_frames.h"

#include <algorithm>

#include "core/error.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass::cli {
namespace {

// Letters, digits, '-', '_' and inner '.' are kept; anything else (a '/' above all, a
// leading '.') becomes '_'.
std::string fileSafe(const std::string& name) {
  std::string safe = name;
  bool leading = true;
  for (char& c : safe) {
    const bool dot = c == '.';
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                      c == '_' || (dot && !leading);
    if (!keep) c = '_';
    leading = leading && dot;
  }
  return safe;
}

std::filesystem::path substitute(const std::filesystem::path& output, const std::string& label) {
  std::string text = output.string();
  const std::string placeholder = kCameraPlaceholder;
  for (size_t at = text.find(placeholder); at != std::string::npos; at = text.find(placeholder, at + label.size()))
    text.replace(at, placeholder.size(), label);
  return text;
}

}  // namespace

std::vector<Frame> selectFrames(const SceneDescription& scene, const std::vector<std::string>& cameras,
                                const std::vector<std::filesystem::path>& outputs) {
  std::vector<size_t> chosen;  // indices into scene.cameras
  auto add = [&](const Camera& camera) {
    const size_t index = size_t(&camera - scene.cameras.data());
    if (std::find(chosen.begin(), chosen.end(), index) == chosen.end()) chosen.push_back(index);
  };
  if (cameras.empty()) add(selectCamera(scene, ""));
  for (const std::string& name : cameras) {
    if (name == "all") {
      if (scene.cameras.empty()) add(selectCamera(scene, ""));  // throws: no camera
      for (const Camera& camera : scene.cameras) add(camera);
    } else {
      add(selectCamera(scene, name));
    }
  }
  if (chosen.size() > 1)
    for (const auto& output : outputs)
      if (output.string().find(kCameraPlaceholder) == std::string::npos)
        throw InputError("output '" + output.string() + "': " + std::to_string(chosen.size()) +
                         " cameras would all write it; put " + kCameraPlaceholder +
                         " in the file name (it becomes each camera's name)");
  std::vector<Frame> frames;
  for (const size_t index : chosen) {
    Frame frame;
    frame.camera = scene.cameras[index];
    frame.label = fileSafe(frame.camera.name);
    // Two cameras whose names read the same in a file name (or none) get their index.
    const bool clash = std::any_of(chosen.begin(), chosen.end(), [&](size_t other) {
      return other != index && fileSafe(scene.cameras[other].name) == frame.label;
    });
    if (frame.label.empty() || clash) frame.label = "camera" + std::to_string(index);
    for (const auto& output : outputs) frame.outputs.push_back(substitute(output, frame.label));
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace twopass::cli
