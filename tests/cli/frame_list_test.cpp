// --frames lists, output patterns with frame numbers, the batch's progress line and the
// per-frame seed, each against values worked out by hand.
#include <gtest/gtest.h>

#include "cli/batch_progress.h"
#include "cli/options.h"
#include "cli/render_frames.h"
#include "core/error.h"
#include "core/rng.h"
#include "render/render_request.h"

namespace twopass::cli {
namespace {

using Frames = std::vector<int64_t>;

std::string refusal(const std::string& text) {
  try {
    parseFrameList(text);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(FrameList, RangesListsAndSteps) {
  EXPECT_EQ(parseFrameList("7"), Frames({7}));
  EXPECT_EQ(parseFrameList("1-5"), Frames({1, 2, 3, 4, 5}));
  EXPECT_EQ(parseFrameList("1-10x3"), Frames({1, 4, 7, 10}));
  EXPECT_EQ(parseFrameList("1-11x3"), Frames({1, 4, 7, 10}));  // the step need not land on the end
  EXPECT_EQ(parseFrameList("0-0"), Frames({0}));
  EXPECT_EQ(parseFrameList("9,2,5-6"), Frames({9, 2, 5, 6}));  // in the order given
  EXPECT_EQ(parseFrameList("1-4,3-6"), Frames({1, 2, 3, 4, 5, 6}));  // each frame once
  EXPECT_EQ(parseFrameList("1-240x2").size(), 120u);
  EXPECT_EQ(parseFrameList("999999999"), Frames({999999999}));
}

TEST(FrameList, MistakesAreRefusedNamingTheItem) {
  EXPECT_NE(refusal("").find("option --frames: no frames given"), std::string::npos);
  EXPECT_NE(refusal("240-1").find("'240-1': the range runs backwards (240 is after 1)"), std::string::npos);
  EXPECT_NE(refusal("1-10x0").find("'1-10x0': the step must be at least 1"), std::string::npos);
  for (const char* bad : {"a", "1-", "-5", "1,,2", "1-5x", "1.5", " 1", "1-2-3", "1000000000", "1x2"})
    EXPECT_NE(refusal(bad).find("option --frames: '"), std::string::npos) << bad << ": " << refusal(bad);
  EXPECT_NE(refusal("-5").find("expected a frame number from 0 to 999999999"), std::string::npos);
  EXPECT_NE(refusal("0-999999999").find("more than 1000000 frames"), std::string::npos);
}

TEST(FramePattern, HashesPadAndFrameIsThePlainNumber) {
  EXPECT_EQ(expandFramePattern("frames/kitchen.####.exr", 7), "frames/kitchen.0007.exr");
  EXPECT_EQ(expandFramePattern("k.#.exr", 7), "k.7.exr");
  EXPECT_EQ(expandFramePattern("k.##.exr", 12345), "k.12345.exr");  // more digits when needed
  EXPECT_EQ(expandFramePattern("k_{frame}.png", 42), "k_42.png");
  EXPECT_EQ(expandFramePattern("#/k.###.{frame}.exr", 3), "3/k.003.3.exr");
  EXPECT_EQ(expandFramePattern("still.exr", 3), "still.exr");
  EXPECT_TRUE(hasFramePlaceholder("a.#.exr"));
  EXPECT_TRUE(hasFramePlaceholder("a{frame}.exr"));
  EXPECT_FALSE(hasFramePlaceholder("a{camera}.exr"));
}

TEST(FrameOptions, FpsAndOverwriteNeedFrames) {
  auto refused = [](const std::vector<std::string>& args) -> std::string {
    try {
      parseRenderOptions(args);
    } catch (const InputError& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_EQ(refused({"--fps", "30"}), "option --fps needs --frames");
  EXPECT_EQ(refused({"--overwrite"}), "option --overwrite needs --frames");
  EXPECT_NE(refused({"--method", "firstpass", "--frames", "1-3", "--preview-every", "2"}).find("--preview-every"),
            std::string::npos);
  const RenderOptions options = parseRenderOptions({"--frames", "1-3", "--fps", "30", "--overwrite"});
  EXPECT_EQ(*options.frames, Frames({1, 2, 3}));
  EXPECT_EQ(options.fps, 30);
  EXPECT_TRUE(options.overwrite);
  EXPECT_EQ(parseRenderOptions({"--frames", "1"}).fps, 24);
  EXPECT_FALSE(parseRenderOptions({}).frames);
}

TEST(BatchProgress, FramesDoneOfTotalAndTheBatchEta) {
  BatchProgress batch(4, 0);
  EXPECT_EQ(batch.startLine(10, "cam"), "frame 10, camera \"cam\": 1 of 4 (0 done), batch ETA --:--");
  EXPECT_EQ(batch.barPrefix(), "frame 1/4 ");
  batch.frameDone(30);
  batch.frameDone(50);  // a mean of 40 s a frame, two frames left: 80 s
  EXPECT_EQ(batch.startLine(12, "cam"), "frame 12, camera \"cam\": 3 of 4 (2 done), batch ETA 1:20");
  EXPECT_EQ(batch.barPrefix(), "frame 3/4 ");
  BatchProgress resumed(2, 5);
  resumed.frameDone(3600);
  EXPECT_EQ(resumed.startLine(8, "side"), "frame 8, camera \"side\": 2 of 2 (1 done, 5 rendered before), batch ETA 1:00:00");
}

// The documented mix: a still and frame 0 keep the seed, other frames hash (seed, frame).
TEST(FrameSeed, StillsAndFrameZeroKeepTheSeedOthersMixTheFrameIn) {
  EXPECT_EQ(frameSeed(1, std::nullopt), 1u);
  EXPECT_EQ(frameSeed(1, 0), 1u);
  EXPECT_EQ(frameSeed(1, 5), hashKeys(1, 5, kFrameSeedKey));
  EXPECT_NE(frameSeed(1, 5), frameSeed(1, 6));
  EXPECT_NE(frameSeed(1, 5), frameSeed(2, 5));
}

}  // namespace
}  // namespace twopass::cli
