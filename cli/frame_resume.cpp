#include "cli/frame_resume.h"

#include <optional>

#include "core/error.h"
#include "image/image_output.h"
#include "render/render_request.h"

namespace twopass::cli {
namespace {

using Metadata = std::vector<std::pair<std::string, std::string>>;

std::optional<std::string> lookup(const Metadata& metadata, const std::string& key) {
  for (const auto& [name, value] : metadata)
    if (name == key) return value;
  return std::nullopt;
}

constexpr const char* kRemedy = "; render the batch into another folder, or add --overwrite to render every frame again";

}  // namespace

ExistingFrames findExistingFrames(const std::vector<Frame>& frames, const std::string& sceneHash,
                                  const std::string& method) {
  ExistingFrames existing;
  existing.done.assign(frames.size(), false);
  for (size_t k = 0; k < frames.size(); ++k) {
    bool all = !frames[k].outputs.empty();
    for (const auto& output : frames[k].outputs) {
      std::error_code error;
      if (!std::filesystem::exists(output, error)) {
        all = false;
        continue;
      }
      // Appended piece by piece: `"'" + std::string` trips a GCC 12 -Wrestrict false positive.
      std::string file = "'";
      file += output.string();
      file += "'";
      const Metadata metadata = readImageMetadata(output);
      const auto scene = lookup(metadata, kSceneHashKey), frame = lookup(metadata, kFrameKey);
      if (!scene || !frame)
        throw InputError(file + " exists but is no frame of a twopass batch (it records no scene hash and frame "
                         "number)" + kRemedy);
      if (*scene != sceneHash)
        throw InputError(file + " was rendered from another scene (scene hash " + *scene + ", this scene's is " +
                         sceneHash + "): a batch does not mix frames of two scenes" + kRemedy);
      if (*frame != std::to_string(*frames[k].number))
        throw InputError(file + " holds frame " + *frame + ", not frame " + std::to_string(*frames[k].number) + kRemedy);
      const auto made = lookup(metadata, "method");
      if (made && *made != method)
        throw InputError(file + " was rendered with --method " + *made + ", not " + method + kRemedy);
      if (const auto pass1 = lookup(metadata, kPass1HashKey)) {
        if (existing.pass1Hash.empty()) {
          existing.pass1Hash = *pass1;
          existing.pass1HashFile = output.string();
        } else if (*pass1 != existing.pass1Hash) {
          throw InputError(file + " and '" + existing.pass1HashFile + "' were rendered from two pass-1 solutions (" +
                           *pass1 + " and " + existing.pass1Hash + ")" + kRemedy);
        }
      }
    }
    existing.done[k] = all;
    existing.doneCount += all ? 1 : 0;
  }
  return existing;
}

void checkSamePass1(const ExistingFrames& existing, const std::string& pass1Hash) {
  if (existing.pass1Hash.empty() || pass1Hash.empty() || existing.pass1Hash == pass1Hash) return;
  throw InputError("'" + existing.pass1HashFile + "' and the frames beside it were rendered from another pass-1 "
                   "solution (pass-1 hash " + existing.pass1Hash + ", this run's is " + pass1Hash +
                   "): a batch does not mix frames of two solutions (pass 1 under --time differs from run to run: "
                   "save it once with `twopass pass1` and render every run with --pass1 FILE)" + kRemedy);
}

}  // namespace twopass::cli
