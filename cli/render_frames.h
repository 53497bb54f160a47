// The frames of one `twopass render`: which cameras (--camera, repeatable, or `all`) and the
// output files of each (a {camera} in an -o path becomes the camera's name). Several frames
// render in one process so that the scene, pass 1 and the gather tables are built once.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scene/scene_description.h"

namespace twopass::cli {

struct Frame {
  Camera camera;
  std::string label;  // what {camera} becomes: the name made safe for a file name, or cameraN
  std::vector<std::filesystem::path> outputs;
};

inline constexpr const char* kCameraPlaceholder = "{camera}";

// The cameras asked for, in order, each once: empty -> the first camera; "all" -> every
// camera of the file. With more than one frame every output must hold {camera} (else two
// frames would write one file). Throws InputError naming the camera or output at fault.
std::vector<Frame> selectFrames(const SceneDescription& scene, const std::vector<std::string>& cameras,
                                const std::vector<std::filesystem::path>& outputs);

}  // namespace twopass::cli
