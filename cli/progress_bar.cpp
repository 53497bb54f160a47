#include "cli/progress_bar.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace twopass {
namespace {

using std::chrono::steady_clock;

constexpr int kBarWidth = 20;
constexpr auto kBarInterval = std::chrono::milliseconds(100);  // ~10 redraws a second
constexpr auto kLinesInterval = std::chrono::seconds(5);       // logs stay readable

int terminalColumns() {
  winsize size{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  if (const char* columns = std::getenv("COLUMNS")) {
    const int parsed = std::atoi(columns);
    if (parsed > 0) return parsed;
  }
  return 80;
}

ProgressBar::Mode resolveForStderr(ProgressBar::Mode mode) {
  if (mode != ProgressBar::Mode::Auto) return mode;
  return ::isatty(STDERR_FILENO) ? ProgressBar::Mode::Bar : ProgressBar::Mode::Lines;
}

}  // namespace

std::string formatDuration(double seconds) {
  const long total = std::isfinite(seconds) && seconds > 0 ? long(seconds) : 0;
  char text[32];
  if (total >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", total / 3600, total / 60 % 60, total % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", total / 60, total % 60);
  return text;
}

ProgressBar::ProgressBar(Mode mode)
    : ProgressBar(resolveForStderr(mode), std::cerr, [] { return steady_clock::now(); }, terminalColumns()) {}

ProgressBar::ProgressBar(Mode mode, std::ostream& out, Clock clock, int columns)
    : mode_(mode == Mode::Auto ? Mode::Lines : mode), out_(out), clock_(std::move(clock)), columns_(columns) {}

ProgressBar::~ProgressBar() { finish(); }

ProgressCallback ProgressBar::callback() {
  return [this](const ProgressUpdate& progress) { update(progress); };
}

std::string ProgressBar::formatLine(const ProgressUpdate& update, steady_clock::duration elapsed) {
  // Floor, not round: 100% and a full bar only when the stage is really done.
  const double fraction = std::isfinite(update.fraction) ? std::clamp(update.fraction, 0.0, 1.0) : 0.0;
  const int filled = int(std::floor(fraction * kBarWidth));
  const double seconds = std::chrono::duration<double>(elapsed).count();
  std::string eta;
  if (fraction <= 0)
    eta = "--:--";
  else
    eta = formatDuration(seconds * (1 - fraction) / fraction);  // the stage's pace so far

  std::string line = update.stage + " [" + std::string(std::size_t(filled), '#') +
                     std::string(std::size_t(kBarWidth - filled), '.') + "] " +
                     std::to_string(int(std::floor(fraction * 100))) + "% " + formatDuration(seconds) +
                     " elapsed, ETA " + eta;
  if (!update.detail.empty()) line += ", " + update.detail;
  return line;
}

void ProgressBar::update(const ProgressUpdate& progress) {
  if (mode_ == Mode::Quiet) return;
  std::lock_guard lock(mutex_);
  const steady_clock::time_point now = clock_();  // under the lock: times follow print order
  if (!hasUpdate_ || progress.stage != last_.stage) {
    endStage();
    stageStart_ = now;
    last_ = progress;
    lastUpdateTime_ = now;
    hasUpdate_ = true;
    print(false);  // show every stage as it starts
    return;
  }
  last_ = progress;
  lastUpdateTime_ = now;
  lastPrinted_ = false;
  const auto interval = mode_ == Mode::Bar ? steady_clock::duration(kBarInterval) : steady_clock::duration(kLinesInterval);
  const bool justFinishedOnBar = mode_ == Mode::Bar && progress.fraction >= 1;
  if (now - lastPrint_ >= interval || justFinishedOnBar) print(false);
}

void ProgressBar::finish() {
  if (mode_ == Mode::Quiet) return;
  std::lock_guard lock(mutex_);
  endStage();
  hasUpdate_ = false;
}

void ProgressBar::endStage() {
  if (!hasUpdate_) return;
  if (mode_ == Mode::Bar) {
    if (!lastPrinted_ || lineOpen_) print(true);
  } else if (!lastPrinted_) {
    print(false);
  }
}

void ProgressBar::setPrefix(std::string prefix) {
  std::lock_guard lock(mutex_);
  prefix_ = std::move(prefix);
}

void ProgressBar::print(bool endLine) {
  std::string line = prefix_ + formatLine(last_, lastUpdateTime_ - stageStart_);
  if (mode_ == Mode::Bar) {
    // A line longer than the terminal would wrap and '\r' could no longer redraw it.
    if (columns_ > 1 && int(line.size()) > columns_ - 1) line.resize(std::size_t(columns_ - 1));
    out_ << '\r' << line << "\033[K";
    if (endLine) out_ << '\n';
    lineOpen_ = !endLine;
  } else {
    out_ << line << '\n';
  }
  out_.flush();
  lastPrint_ = lastUpdateTime_;
  lastPrinted_ = true;
}

}  // namespace twopass
