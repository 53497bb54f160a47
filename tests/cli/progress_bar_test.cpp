// The CLI's progress bar. cli/ builds only the `twopass` executable, so this test compiles
// the bar's source directly (it has no main and no dependency beyond core/).
#include "cli/progress_bar.h"

#include <atomic>
#include <gtest/gtest.h>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

namespace twopass {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// A clock the test moves by hand.
struct FakeClock {
  Clock::time_point now{};
  ProgressBar::Clock function() {
    return [this] { return now; };
  }
};

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

int count(const std::string& text, char c) { return int(std::count(text.begin(), text.end(), c)); }

TEST(ProgressBar, FormatsStageBarPercentElapsedEtaAndDetail) {
  // 45% after 12 s: 12 * 0.55 / 0.45 = 14.7 s to go.
  EXPECT_EQ(ProgressBar::formatLine({"pass2", 0.45, "spp 29/64"}, 12s),
            "pass2 [#########...........] 45% 0:12 elapsed, ETA 0:14, spp 29/64");
  EXPECT_EQ(ProgressBar::formatLine({"path", 0.0, ""}, 3s), "path [....................] 0% 0:03 elapsed, ETA --:--");
  EXPECT_EQ(ProgressBar::formatLine({"pass1", 1.0, "done"}, 3725s),
            "pass1 [####################] 100% 1:02:05 elapsed, ETA 0:00, done");
  // Never 100% or a full bar before the end; out-of-range fractions are clamped.
  EXPECT_EQ(ProgressBar::formatLine({"s", 0.999, ""}, 1s).substr(0, 30), "s [###################.] 99% 0");
  EXPECT_EQ(ProgressBar::formatLine({"s", 7.0, ""}, 0s), "s [####################] 100% 0:00 elapsed, ETA 0:00");
}

TEST(ProgressBar, QuietNeverPrints) {
  std::ostringstream out;
  FakeClock clock;
  {
    ProgressBar bar(ProgressBar::Mode::Quiet, out, clock.function());
    ProgressCallback callback = bar.callback();
    for (int i = 0; i <= 10; ++i) {
      clock.now += 10s;
      callback({"pass1", i / 10.0, "x"});
    }
    callback({"pass2", 1.0, ""});
    bar.finish();
  }
  EXPECT_EQ(out.str(), "");
}

TEST(ProgressBar, BarRedrawsInPlaceAtMostTenTimesASecond) {
  std::ostringstream out;
  FakeClock clock;
  ProgressBar bar(ProgressBar::Mode::Bar, out, clock.function());
  ProgressCallback callback = bar.callback();
  callback({"pass2", 0.0, ""});  // shown: a stage start
  for (int ms = 10; ms <= 1000; ms += 10) {  // 100 updates in one second
    clock.now = Clock::time_point(std::chrono::milliseconds(ms));
    callback({"pass2", ms / 2000.0, ""});
  }
  const int redraws = count(out.str(), '\r');
  EXPECT_GE(redraws, 9);
  EXPECT_LE(redraws, 11);
  EXPECT_EQ(count(out.str(), '\n'), 0);  // one line, redrawn
  clock.now += 1ms;
  callback({"pass2", 1.0, ""});  // the end is shown at once
  EXPECT_EQ(count(out.str(), '\r'), redraws + 1);
  bar.finish();
  const std::string text = out.str();
  ASSERT_EQ(text.back(), '\n');
  EXPECT_NE(text.rfind("pass2 [####################] 100% 0:01"), std::string::npos) << text;
}

TEST(ProgressBar, BarLinesAreCutToTheTerminalWidth) {
  std::ostringstream out;
  FakeClock clock;
  ProgressBar bar(ProgressBar::Mode::Bar, out, clock.function(), 40);
  bar.update({"pass1", 0.5, "a long detail that would wrap the line of a narrow terminal"});
  bar.finish();
  for (std::string piece : splitLines(out.str())) {
    piece = piece.substr(piece.rfind('\r') + 1);
    piece = piece.substr(0, piece.find("\033[K"));
    EXPECT_LE(piece.size(), 39u) << piece;
  }
}

TEST(ProgressBar, LinesModePrintsStageStartsEveryFiveSecondsAndTheLastState) {
  std::ostringstream out;
  FakeClock clock;
  ProgressBar bar(ProgressBar::Mode::Lines, out, clock.function());
  for (int second = 0; second <= 12; ++second) {
    clock.now = Clock::time_point(std::chrono::seconds(second));
    bar.update({"pass1", second / 12.0, "iter " + std::to_string(second)});
  }
  clock.now += 1s;
  bar.update({"pass2", 0.0, ""});  // ends pass1 with its last state
  bar.finish();
  const std::vector<std::string> lines = splitLines(out.str());
  ASSERT_EQ(lines.size(), 5u) << out.str();
  // Each line ends in its detail (a search for "iter 5" would also pass "iter 50").
  const auto endsWith = [](const std::string& line, const std::string& end) {
    return line.size() >= end.size() && line.compare(line.size() - end.size(), end.size(), end) == 0;
  };
  EXPECT_TRUE(endsWith(lines[0], ", iter 0")) << lines[0];
  EXPECT_TRUE(endsWith(lines[1], ", iter 5")) << lines[1];
  EXPECT_TRUE(endsWith(lines[2], ", iter 10")) << lines[2];
  EXPECT_EQ(lines[3], "pass1 [####################] 100% 0:12 elapsed, ETA 0:00, iter 12");
  EXPECT_EQ(lines[4], "pass2 [....................] 0% 0:00 elapsed, ETA --:--");
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

TEST(ProgressBar, ManyThreadsProduceWholeLinesOnly) {
  std::ostringstream out;
  std::atomic<long> ticks{0};
  ProgressBar bar(ProgressBar::Mode::Lines, out, [&] { return Clock::time_point(std::chrono::seconds(++ticks)); });
  ProgressCallback callback = bar.callback();
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 500; ++i) callback({"path", i / 500.0, "thread " + std::to_string(t)});
    });
  for (std::thread& thread : threads) thread.join();
  bar.finish();
  const std::regex wellFormed(R"(path \[[#.]{20}\] \d+% \d+:\d\d elapsed, ETA ((\d+:)?\d+:\d\d|--:--), thread \d)");
  const std::vector<std::string> lines = splitLines(out.str());
  EXPECT_GT(lines.size(), 100u);  // one every 5 s of a clock that moves 1 s per update
  for (const std::string& line : lines) EXPECT_TRUE(std::regex_match(line, wellFormed)) << line;
}

}  // namespace
}  // namespace twopass
