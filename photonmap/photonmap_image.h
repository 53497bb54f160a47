// The photon maps seen from a camera, through the one camera render loop
// (image/camera_render.h). Camera rays pass through mirrors and glass (emission seen
// directly or through them counts); at the first diffuse hit: its emission, direct light by
// next-event estimation (one light sample and shadow ray), caustics from the caustic map's
// radiance estimate, and indirect light by a final gather: cosine-sampled gather rays that
// follow mirrors and glass to their first diffuse hit and read the global map's estimate
// there, without its emission (next-event estimation and the caustic map have that light).
// Every gather ray reads the map at its hit, however short (Jensen's shortcut for short
// rays is not built: corners show the estimate's blur there). Media are ignored.
#pragma once

#include <chrono>

#include "core/cancel.h"
#include "core/progress.h"
#include "image/camera_render.h"
#include "photonmap/photon_tracer.h"
#include "scene/render_scene.h"

namespace twopass {

struct PhotonMapImageSettings : CameraRenderSettings {
  PhotonMapImageSettings() { samplesPerPixel = 16; }
  // Gather rays per pixel sample (the progressive passes add samples, and so gather rays).
  int gatherRays = 1;
};

// Throws InputError for bad gather settings (and what validateCameraRenderSettings refuses).
void validatePhotonMapImageSettings(const PhotonMapImageSettings& settings);

// Layers: "" (R, G, B, A); "direct", "caustic", "indirect" (R, G, B): the beauty's parts but
// seen emission; "albedo" at the first diffuse hit; "N" and "Z" as the path tracer's.
// Metadata: method=photonmap, photonGlobalStored, photonGlobalEmitted, photonCausticStored,
// photonCausticEmitted, photonBytes, photonTraceSeconds, photonBuildSeconds, photonNeighbours,
// photonMaxRadius, photonFilter, gatherRays. Bit-identical for any thread count.
CameraRenderResult renderPhotonMap(const RenderScene& scene, const LightSampler& lights, const PhotonMaps& maps,
                                   const Camera& camera, const PhotonMapImageSettings& settings,
                                   const CancelToken& cancel, const ProgressCallback& progress,
                                   std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());

}  // namespace twopass
