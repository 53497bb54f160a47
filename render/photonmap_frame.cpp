#include "render/photonmap_frame.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "photonmap/photonmap_image.h"
#include "render/method_frame.h"
#include "scene/light_sampler.h"

namespace twopass {
namespace {

using Clock = std::chrono::steady_clock;

std::string megabytes(size_t bytes) {
  const std::string text = std::to_string(double(bytes) / (1 << 20));
  return text.substr(0, text.find('.') + 2) + " MB";
}

}  // namespace

FrameResult renderPhotonMapFrame(MethodContext& c) {
  const double budget = c.request.timeBudgetSeconds;
  const PhotonMapRequest& asked = c.request.photonMap;
  const LightSampler lights(c.scene);
  const bool computed = !c.shared.photonMaps;
  if (computed) {
    PhotonMapSettings settings;
    settings.globalPhotons = asked.globalPhotons.value_or(settings.globalPhotons);
    settings.causticPhotons = asked.causticPhotons.value_or(settings.causticPhotons);
    settings.neighbours = asked.neighbours.value_or(settings.neighbours);
    settings.maxRadius = asked.maxRadius.value_or(settings.maxRadius);
    settings.filter = asked.filter.value_or(settings.filter);
    settings.seed = c.request.seed;
    settings.timeBudgetSeconds = budget * kPhotonTraceShare;
    if (lights.lightCount() == 0) c.observer.warning("photonmap: the scene has no lights: the maps are empty");
    const PhotonMaps& maps =
        c.shared.photonMaps.emplace(tracePhotonMaps(c.scene, lights, settings, c.observer.progress(), &c.cancel));
    if (budget > 0 && maps.global.size() < settings.globalPhotons && !maps.statistics.interrupted)
      c.observer.warning("photonmap: the time budget's share stopped the global map at " +
                         std::to_string(maps.global.size()) + " of " + std::to_string(settings.globalPhotons) +
                         " photons");
  }
  const PhotonMaps& maps = *c.shared.photonMaps;
  PhotonMapImageSettings settings;
  setFrame(settings, c);
  settings.gatherRays = asked.gatherRays.value_or(settings.gatherRays);
  if (budget > 0) {
    settings.timeBudgetSeconds = std::max(1e-3, budget - secondsSince(c.start));
    settings.samplesPerPixel = c.request.samplesPerPixel.value_or(0);
  } else {
    settings.samplesPerPixel = c.request.samplesPerPixel.value_or(settings.samplesPerPixel);
  }
  // Interrupted while tracing: the image of the photons traced is still shown in full.
  const bool interruptedBefore = c.cancel.cancelled();
  const CancelToken notCancelled;
  CameraRenderResult render = renderPhotonMap(c.scene, lights, maps, c.frame.camera, settings,
                                              interruptedBefore ? notCancelled : c.cancel, c.observer.progress(),
                                              Clock::now());
  render.interrupted |= interruptedBefore;
  const PhotonStatistics& s = maps.statistics;
  const std::string caustic =
      !s.hasSpecular                     ? "caustic map empty (no mirror or glass)"
      : maps.settings.causticPhotons == 0 ? "no caustic map (--caustic-photons 0)"
                     : std::to_string(maps.caustic.size()) + " caustic of " + std::to_string(s.causticEmitted) + " emitted";
  const std::string summary =
      "photons: " + std::to_string(maps.global.size()) + " global of " + std::to_string(s.globalEmitted) +
      " emitted, " + caustic + ", " + megabytes(maps.bytes()) +
      (computed ? " in " + std::to_string(s.tracingSeconds + s.buildSeconds) + " s" : " (the first frame's)") +
      "; image " + std::to_string(render.samplesPerPixel) + " spp in " + std::to_string(render.seconds) + " s";
  FrameResult result = frameResult(std::move(render), c, summary);
  result.pass1Reused = !computed;
  return result;
}

}  // namespace twopass
