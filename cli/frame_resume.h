// Resuming a batch of --frames: the frames whose outputs are already there are skipped, and a
// batch refuses to mix in frames of another scene, method or pass-1 solution. Writes are
// atomic (image/image_output.h) and an interrupted frame is not written, so an output that
// exists is a finished frame; its metadata (render/render_request.h) says what made it.
#pragma once

#include <string>
#include <vector>

#include "cli/render_frames.h"

namespace twopass::cli {

struct ExistingFrames {
  std::vector<bool> done;  // per frame of the batch: every output exists
  size_t doneCount = 0;
  std::string pass1Hash;      // what the existing frames read ("" when none records one)
  std::string pass1HashFile;  // one of them, for messages
};

// Reads the metadata of every existing output. Throws InputError naming the file when one
// was rendered from another scene (kSceneHashKey differs from `sceneHash`), with another
// method, as another frame, is no frame of a twopass batch, or when two of them read
// different pass-1 solutions.
ExistingFrames findExistingFrames(const std::vector<Frame>& frames, const std::string& sceneHash,
                                  const std::string& method);

// Throws InputError when the existing frames read a pass-1 solution other than `pass1Hash`
// (the one this run computed or loaded).
void checkSamePass1(const ExistingFrames& existing, const std::string& pass1Hash);

}  // namespace twopass::cli
