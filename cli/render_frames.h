// The frames of one `twopass render`: which cameras (--camera, repeatable, or `all`), which
// frames of the animation (--frames), and the output files of each (a {camera} in an -o path
// becomes the camera's name; with --frames, a run of # the frame number zero-padded to as
// many digits and {frame} the number as it is). Several frames render in one process so
// that the scene, pass 1 and the gather tables are built once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene_description.h"

namespace twopass::cli {

struct Frame {
  Camera camera;      // posed for its frame number
  size_t cameraIndex = 0;  // into SceneDescription::cameras
  std::string label;  // what {camera} becomes: the name made safe for a file name, or cameraN
  std::optional<int64_t> number;  // the animation frame (--frames); none for a still
  std::vector<std::filesystem::path> outputs;
};

inline constexpr const char* kCameraPlaceholder = "{camera}";
inline constexpr const char* kFramePlaceholder = "{frame}";
// A batch of more frames than this is refused as a mistake (a range typed wrong).
inline constexpr size_t kMaxFrames = 1'000'000;

// `--frames`: comma-separated items, each a frame N, a range A-B (both included) or a range
// with a step A-BxS (A, A+S, ... up to B), frame numbers from 0 to 999,999,999; in the order
// given, each frame once. Throws InputError naming --frames and the item at fault.
std::vector<int64_t> parseFrameList(const std::string& text);

// The shortest --frames text (runs as A-B or A-BxS) that parseFrameList reads back as
// `frames` (distinct numbers, in their order): how a farm hands each task its chunk.
std::string frameListText(const std::vector<int64_t>& frames);

// Whether an output pattern holds a frame placeholder (# or {frame}).
bool hasFramePlaceholder(const std::string& pattern);
// Every run of # becomes `frame` zero-padded to the run's length (more digits when it needs
// them), every {frame} the number as it is.
std::string expandFramePattern(const std::string& pattern, int64_t frame);

// The cameras asked for, in order, each once: empty -> the first camera; "all" -> every
// camera of the file. With more than one frame every output must hold {camera} (else two
// frames would write one file). Throws InputError naming the camera or output at fault.
std::vector<Frame> selectFrames(const SceneDescription& scene, const std::vector<std::string>& cameras,
                                const std::vector<std::filesystem::path>& outputs);

// The batch of --frames: for each number in order, each of `cameras` (selectFrames) posed at
// number / fps (cameraAt), its outputs' frame placeholders expanded. With several numbers
// every output must hold a frame placeholder. Throws InputError naming the output at fault,
// or a camera whose pose at a frame is degenerate.
std::vector<Frame> animateFrames(const SceneDescription& scene, const std::vector<Frame>& cameras,
                                 const std::vector<int64_t>& numbers, double fps);

}  // namespace twopass::cli
