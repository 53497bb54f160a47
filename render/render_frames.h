// The method layer's entry points: render frames of one scene with a method, sharing pass 1
// and the gather tables between them, or compute pass 1 alone.
#pragma once

#include <span>
#include <string>

#include "core/cancel.h"
#include "pass1_solution/pass1_solution.h"
#include "render/render_request.h"
#include "scene/render_scene.h"

namespace twopass {

// Renders each frame in order with request.method, handing each result to the observer as
// it is done, its metadata holding kSceneHashKey, kPass1HashKey (two-pass methods) and
// kFrameKey (frames of an animation). Stops after an interrupted frame; returns false then. Throws InputError for an
// unknown method, bad settings or an unusable pass-1 file.
bool renderFrames(const RenderScene& scene, std::span<const FrameRequest> frames, const RenderRequest& request,
                  const CancelToken& cancel, RenderObserver& observer);

// A hash as the images' metadata writes it: 16 lower-case hex digits.
std::string hashText(uint64_t hash);
// hashText(hashSceneForPass1(scene)): what kSceneHashKey holds for this scene.
std::string sceneHashText(const RenderScene& scene);

// Pass 1 alone within request.timeBudgetSeconds (0: by particles), as `twopass pass1`;
// warns through the observer when it stopped before its incremental phase ended.
Pass1Solution computePass1(const RenderScene& scene, const RenderRequest& request, const CancelToken& cancel,
                           RenderObserver& observer);

}  // namespace twopass
