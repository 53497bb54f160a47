// Turns ProgressUpdates (core/progress.h) into a live bar on a terminal, plain periodic lines
// in logs, or nothing:
//   pass2 [#########...........] 45% 0:12 elapsed, ETA 0:15, spp 29/64
// Times are per stage (the fraction is per stage); a new stage ends the previous stage's line.
#pragma once

#include <chrono>
#include <functional>
#include <iosfwd>
#include <mutex>
#include <string>

#include "core/progress.h"

namespace twopass {

// "m:ss", or "h:mm:ss" from an hour on (0:00 for anything not positive and finite).
std::string formatDuration(double seconds);

class ProgressBar {
 public:
  enum class Mode {
    Auto,   // Bar when stderr is a terminal, Lines otherwise
    Bar,    // one line redrawn in place with '\r', at most ~10 times a second
    Lines,  // a plain line at each stage start, then every ~5 s, and the stage's last state
    Quiet,  // never prints
  };
  using Clock = std::function<std::chrono::steady_clock::time_point()>;

  // Prints to stderr; Bar lines are cut to the terminal's width.
  explicit ProgressBar(Mode mode = Mode::Auto);
  // For tests and embedding: another stream, clock and width (Auto then means Lines).
  ProgressBar(Mode mode, std::ostream& out, Clock clock, int columns = 80);
  ~ProgressBar();  // finish()

  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Thread-safe and cheap when throttled. The callback refers to this object: keep the
  // ProgressBar alive while any copy of it may be called.
  ProgressCallback callback();
  void update(const ProgressUpdate& update);

  // Prints the last state if it has not been shown and ends the line. Later updates start anew.
  void finish();

  // Text shown before every line, e.g. "frame 3/10 " in a batch of frames.
  void setPrefix(std::string prefix);

  // The text of one line, without the '\r' or newline (exposed for tests).
  static std::string formatLine(const ProgressUpdate& update, std::chrono::steady_clock::duration elapsed);

 private:
  // Both with mutex_ held.
  void endStage();  // shows the stage's last state and ends its line
  void print(bool endLine);

  Mode mode_;
  std::ostream& out_;
  Clock clock_;
  int columns_;
  std::string prefix_;

  std::mutex mutex_;
  ProgressUpdate last_;
  bool hasUpdate_ = false;
  bool lastPrinted_ = false;
  bool lineOpen_ = false;  // Bar: a line without its newline is on screen
  std::chrono::steady_clock::time_point stageStart_{}, lastUpdateTime_{}, lastPrint_{};
};

}  // namespace twopass
