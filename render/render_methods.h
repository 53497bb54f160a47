// The methods by name: one table, so adding a method is adding one entry. Each entry renders
// one frame from what the frames of a run share (pass 1 and the gather tables, made by the
// first frame that needs them).
#pragma once

#include <chrono>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/cancel.h"
#include "pass1_solution/pass1_solution.h"
#include "pass2_gather/gather_mixture.h"
#include "photonmap/photon_tracer.h"
#include "radiosity/radiosity_solver.h"
#include "render/render_request.h"
#include "scene/render_scene.h"

namespace twopass {

// What the frames of one run share. The solution stays in place once made: the tables point
// into it.
struct SharedPasses {
  std::optional<Pass1Solution> solution;
  std::optional<GatherMixture> tables;
  std::optional<RadiositySolution> radiosity;  // view-independent too: solved once per run
  std::optional<PhotonMaps> photonMaps;        // so are the photon maps: traced once per run
};

struct MethodContext {
  const RenderScene& scene;
  const FrameRequest& frame;
  const RenderRequest& request;
  SharedPasses& shared;
  const CancelToken& cancel;
  RenderObserver& observer;
  size_t frameIndex = 0;
  std::chrono::steady_clock::time_point start;  // the frame's start: its budget counts from here
};

// The families of options a method reads: a caller accepts an option only with the methods
// that read it.
enum MethodOptions : uint8_t {
  kCommonOptions = 1,       // size, samples, time, seed, depth, outputs
  kPass1Options = 2,        // pass 1 computed or loaded (particles, eps, --pass1, shading)
  kGatherOptions = 4,       // pass 2's gather (alpha, mirror and glass light, roulette, share)
  kFinalGatherOptions = 8,  // final's reads of pass 1 (short rays, stand-ins)
  kPreviewOptions = 16,     // images of pass 1 while it runs
  kRadiosityOptions = 32,   // the radiosity baseline's mesh, stopping and ambient term
  kPhotonMapOptions = 64,   // the photon-map baseline's photon counts, estimates and gather
};

struct RenderMethod {
  std::string_view name;
  std::string_view description;  // for --help
  uint8_t options = kCommonOptions;  // MethodOptions it reads
  FrameResult (*renderFrame)(MethodContext& context) = nullptr;
  bool rendersMedia = false;  // false: participating media act as vacuum (with a warning)
};

// In the order --help lists them; the first is the default.
std::span<const RenderMethod> renderMethods();
const RenderMethod* findRenderMethod(std::string_view name);  // nullptr if unknown
std::string renderMethodNames();                             // "final, guided, firstpass, path"

// The warning for a scene whose participating media `what` ignores ("" when it has none or
// renders them).
std::string mediaIgnoredWarning(const RenderScene& scene, std::string_view what, bool rendersMedia);

}  // namespace twopass
