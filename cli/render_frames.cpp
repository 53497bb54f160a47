#include "cli/render_frames.h"

#include <algorithm>
#include <unordered_set>

#include "core/error.h"
#include "scene/camera_path.h"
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

// A frame number of --frames: digits only, at most 999,999,999.
int64_t parseFrameNumber(const std::string& text, const std::string& item) {
  const bool digits = !text.empty() && text.size() <= 9 && text.find_first_not_of("0123456789") == std::string::npos;
  if (!digits)
    throw InputError("option --frames: '" + item + "': expected a frame number from 0 to 999999999" +
                     (text.empty() ? std::string() : ", got '" + text + "'") +
                     " (frames are given as N, A-B or A-BxSTEP, separated by commas)");
  return std::stoll(text);
}

}  // namespace

std::vector<int64_t> parseFrameList(const std::string& text) {
  if (text.empty()) throw InputError("option --frames: no frames given (e.g. 1-240, 1,5,9 or 1-240x2)");
  std::vector<int64_t> frames;
  std::unordered_set<int64_t> seen;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    int64_t first = 0, last = 0, step = 1;
    const size_t dash = item.find('-');
    if (dash == std::string::npos) {
      first = last = parseFrameNumber(item, item);
    } else {
      const size_t x = item.find('x', dash);
      first = parseFrameNumber(item.substr(0, dash), item);
      last = parseFrameNumber(item.substr(dash + 1, x == std::string::npos ? std::string::npos : x - dash - 1), item);
      if (x != std::string::npos) {
        step = parseFrameNumber(item.substr(x + 1), item);
        if (step == 0) throw InputError("option --frames: '" + item + "': the step must be at least 1");
      }
      if (last < first)
        throw InputError("option --frames: '" + item + "': the range runs backwards (" + std::to_string(first) +
                         " is after " + std::to_string(last) + ")");
    }
    for (int64_t f = first; f <= last; f += step) {
      if (!seen.insert(f).second) continue;
      if (frames.size() == kMaxFrames)
        throw InputError("option --frames: '" + text + "' makes more than " + std::to_string(kMaxFrames) + " frames");
      frames.push_back(f);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return frames;
}

std::string frameListText(const std::vector<int64_t>& frames) {
  std::string text;
  for (size_t k = 0; k < frames.size();) {
    // The longest run from k that climbs by one step; two frames a step apart stay two items.
    size_t end = k + 1;
    const int64_t step = end < frames.size() ? frames[end] - frames[k] : 0;
    while (step > 0 && end < frames.size() && frames[end] - frames[end - 1] == step) ++end;
    const size_t run = end - k;
    if (!text.empty()) text += ',';
    text += std::to_string(frames[k]);
    if (run >= 3 || (run == 2 && step == 1)) {
      text += '-' + std::to_string(frames[end - 1]);
      if (step > 1) text += 'x' + std::to_string(step);
      k = end;
    } else {
      ++k;
    }
  }
  return text;
}

bool hasFramePlaceholder(const std::string& pattern) {
  return pattern.find('#') != std::string::npos || pattern.find(kFramePlaceholder) != std::string::npos;
}

std::string expandFramePattern(const std::string& pattern, int64_t frame) {
  const std::string number = std::to_string(frame);
  std::string out;
  for (size_t k = 0; k < pattern.size();) {
    if (pattern[k] == '#') {
      size_t run = 0;
      while (k + run < pattern.size() && pattern[k + run] == '#') ++run;
      out += std::string(run > number.size() ? run - number.size() : 0, '0') + number;
      k += run;
    } else if (pattern.compare(k, std::string(kFramePlaceholder).size(), kFramePlaceholder) == 0) {
      out += number;
      k += std::string(kFramePlaceholder).size();
    } else {
      out += pattern[k++];
    }
  }
  return out;
}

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
    frame.cameraIndex = index;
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

std::vector<Frame> animateFrames(const SceneDescription& scene, const std::vector<Frame>& cameras,
                                 const std::vector<int64_t>& numbers, double fps) {
  if (numbers.size() > 1)
    for (const Frame& camera : cameras)
      for (const auto& output : camera.outputs)
        if (!hasFramePlaceholder(output.string()))
          throw InputError("output '" + output.string() + "': " + std::to_string(numbers.size()) +
                           " frames would all write it; put #### (the frame number, zero-padded to as many digits "
                           "as there are #) or " + kFramePlaceholder + " in the file name");
  std::vector<Frame> frames;
  frames.reserve(numbers.size() * cameras.size());
  for (const int64_t number : numbers)
    for (const Frame& camera : cameras) {
      Frame frame = camera;
      frame.number = number;
      frame.camera = cameraAt(scene, camera.cameraIndex, double(number) / fps);
      for (auto& output : frame.outputs) output = expandFramePattern(output.string(), number);
      frames.push_back(std::move(frame));
    }
  return frames;
}

}  // namespace twopass::cli
