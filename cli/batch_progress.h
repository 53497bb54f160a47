// Where a batch of --frames stands, for the user: frames done of the total, an estimate of
// the time the whole batch still needs, and the prefix of the current frame's progress bar.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace twopass::cli {

class BatchProgress {
 public:
  // `toRender` frames in this run; `skipped` more were rendered by an earlier run.
  BatchProgress(size_t toRender, size_t skipped) : toRender_(toRender), skipped_(skipped) {}

  // A frame of this run is finished: `seconds` is its own render, pass 1 not included (pass 1
  // is made once, by the first frame).
  void frameDone(double seconds) {
    ++done_;
    seconds_ += seconds;
  }

  // Before frame `number` (of camera `camera`):
  //   frame 12, camera "cam": 3 of 10 (2 done, 5 rendered before), batch ETA 1:23
  // The ETA is the frames left, this one included, times the mean of those done so far
  // ("--:--" before the first); "rendered before" only when some were skipped.
  std::string startLine(int64_t number, const std::string& camera) const;
  // "frame 3/10 ": what the current frame's bar lines begin with.
  std::string barPrefix() const;

 private:
  size_t toRender_, skipped_;
  size_t done_ = 0;
  double seconds_ = 0;
};

}  // namespace twopass::cli
