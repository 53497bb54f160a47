#include "cli/batch_progress.h"

#include "cli/progress_bar.h"

namespace twopass::cli {

std::string BatchProgress::startLine(int64_t number, const std::string& camera) const {
  std::string line = "frame " + std::to_string(number) + ", camera \"" + camera + "\": " + std::to_string(done_ + 1) +
                     " of " + std::to_string(toRender_) + " (" + std::to_string(done_) + " done";
  if (skipped_ > 0) line += ", " + std::to_string(skipped_) + " rendered before";
  line += "), batch ETA ";
  line += done_ == 0 ? std::string("--:--") : formatDuration(seconds_ / double(done_) * double(toRender_ - done_));
  return line;
}

std::string BatchProgress::barPrefix() const {
  return "frame " + std::to_string(done_ + 1) + "/" + std::to_string(toRender_) + " ";
}

}  // namespace twopass::cli
