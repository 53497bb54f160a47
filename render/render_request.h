// The method layer's vocabulary: what a caller (the command line, the benchmarks, batch work)
// asks of a render, and what it gets back, frame by frame. Nothing here reads or writes files
// of its own except a saved pass-1 solution named by the request.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/progress.h"
#include "core/rng.h"
#include "image/rendered_image.h"
#include "pass1_solution/pass1_solution.h"
#include "pass2_gather/pass2_settings.h"
#include "photonmap/photon_map_settings.h"
#include "scene/scene_description.h"

namespace twopass {

// Pass 1 as the user sets it; time budgets come from the request's budget.
struct Pass1Request {
  std::optional<uint64_t> particles;  // default: Pass1Settings' count, unless a time budget is given
  std::optional<float> eps;
  std::optional<float> minAreaFraction;
  std::optional<uint64_t> memoryLimitBytes;  // default: Pass1Settings' (half the machine's memory)
};

// The radiosity baseline as the user sets it; unset: RadiositySettings' defaults.
struct RadiosityRequest {
  std::optional<float> elementSize;      // metres
  std::optional<double> unshotFraction;  // stop once the unshot power is this fraction of the emitted
  bool ambient = true;                   // the ambient term in the image
};

// The photon-map baseline as the user sets it; unset: PhotonMapSettings' and
// PhotonMapImageSettings' defaults.
struct PhotonMapRequest {
  std::optional<uint64_t> globalPhotons, causticPhotons;
  std::optional<int> neighbours;
  std::optional<float> maxRadius;  // metres
  std::optional<PhotonFilter> filter;
  std::optional<int> gatherRays;
};

struct RenderRequest {
  std::string method = "final";         // a name of renderMethods()
  std::optional<int> samplesPerPixel;   // default: the method's (unlimited under a time budget)
  double timeBudgetSeconds = 0;         // per frame; the first frame's covers pass 1 (0: none)
  uint64_t seed = 1;
  int maxDepth = 64;
  bool smoothShading = true;            // the first-pass image, and what final's gather rays read
  // Two-pass methods.
  Pass1Request pass1;
  std::filesystem::path pass1File;      // load this solution instead of computing pass 1
  std::optional<double> pass1TimeShare;  // pass 1's share of a time budget (default: the method's)
  int previewEvery = 0;                 // firstpass: a preview every K pass-1 iterations
  // The gather's own options (alpha, short rays, stand-ins...); its camera-render fields
  // (size, samples, time, depth, seed) are ignored: they come from the request and the frame.
  Pass2Settings gather;
  RadiosityRequest radiosity;  // --method radiosity (its shading is smoothShading)
  PhotonMapRequest photonMap;  // --method photonmap
};

struct FrameRequest {
  Camera camera;
  int width = 0, height = 0;
  // The animation frame this is (a batch of --frames), none for a still: it seeds the
  // frame's camera render (frameSeed) and goes into its metadata.
  std::optional<int64_t> frame;
};

// The seed of a frame's camera render: the request's own for a still, and for frame 0 (so
// that frame 0 of a camera standing still is the still image); any other frame mixes its
// number in, hashKeys(seed, frame, kFrameSeedKey) (core/rng.h), so that the noise of
// successive frames is independent instead of sticking to the screen. Pass 1 always takes
// the request's seed: every frame of a batch reads the one solution.
inline constexpr uint64_t kFrameSeedKey = 0x6672'616d'6573'6565ull;  // "frameseed"
constexpr uint64_t frameSeed(uint64_t seed, std::optional<int64_t> frame) {
  if (!frame || *frame == 0) return seed;
  return hashKeys(seed, uint64_t(*frame), kFrameSeedKey);
}

// Metadata keys that renderFrames adds to every image: hex hashes of the scene
// (hashSceneForPass1: geometry, materials, textures, lights) and of the pass-1 solution the
// frame read (hashSolution; two-pass methods only), and the frame number (frames only).
inline constexpr const char* kSceneHashKey = "sceneHash";
inline constexpr const char* kPass1HashKey = "pass1Hash";
inline constexpr const char* kFrameKey = "frame";

struct FrameResult {
  RenderedImage image;
  std::string summary;  // one line for the user: samples, time, pass 1's size
  bool interrupted = false;
  int samplesPerPixel = 0;
  double renderSeconds = 0;      // the image's own render, its tables included
  double wallSeconds = 0;        // the whole frame, pass 1 included when this frame made it
  Pass1Statistics pass1;         // of the solution the frame used (zero for the path tracer)
  bool pass1Reused = false;      // made by an earlier frame, or loaded from a file
};

// What a caller sees of a run; every call comes from the calling thread except progress
// callbacks, which may come from any thread.
class RenderObserver {
 public:
  virtual ~RenderObserver() = default;
  virtual void frameStarted(size_t /*frame*/, size_t /*frames*/) {}
  // The progress sink of the current frame.
  virtual ProgressCallback progress() { return {}; }
  virtual void warning(const std::string& /*message*/) {}
  // A rough image while pass 1 runs (RenderRequest::previewEvery).
  virtual void preview(size_t /*frame*/, const RenderedImage& /*image*/) {}
  virtual void frameFinished(size_t /*frame*/, FrameResult& /*result*/) {}
};

}  // namespace twopass
