#include "pass2_gather/gather_integrator.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/flush_to_zero.h"
#include "pass2_gather/gather_tracer.h"
#include "pass2_gather/mixture_learning.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {
namespace {

void validate(const Pass2Settings& s) {
  validateCameraRenderSettings(s, "pass 2");
  if (!(s.alpha >= Pass2Settings::kMinAlpha && s.alpha <= 1.0f))
    throw InputError("pass 2: alpha (BSDF share of the gather) must be in [" + std::to_string(Pass2Settings::kMinAlpha) +
                     ", 1]: without BSDF sampling light that pass 1 missed would be lost");
  if (!(s.shortRayFactor >= 0.0f) || !std::isfinite(s.shortRayFactor))
    throw InputError("pass 2: the short-ray factor must be a non-negative number");
  if (s.mediumPoints < 1 || s.mediumPoints > Pass2Settings::kMaxMediumPoints)
    throw InputError("pass 2: the gathering points per medium segment must be 1 to " +
                     std::to_string(Pass2Settings::kMaxMediumPoints));
  if (!(s.causticStandInMaxShare >= 0.0f))
    throw InputError("pass 2: the caustic stand-in's share of the irradiance must be a non-negative number");
  if (!(s.linkStandInSolidAngle >= 0.0f) || !(s.linkStandInSolidAngle <= 4.0f * kPi))
    throw InputError("pass 2: the link stand-in solid angle must be in [0, 4 pi] steradians");
}

// Layers after the beauty: direct and indirect (parts of it), then firstpass and albedo.
class GatherWorker final : public PixelWorker {
 public:
  explicit GatherWorker(const GatherTracer& tracer) : tracer_(tracer) {}
  FilmSample trace(int x, int y, uint32_t sampleIndex) const override {
    const GatherSample gather = tracer_.trace(x, y, sampleIndex);
    return toFilmSample(gather, {gather.direct, gather.indirect, gather.firstPass, gather.albedo});
  }

 private:
  const GatherTracer& tracer_;
};

}  // namespace

GatherMixture buildGatherTables(const RenderScene& scene, const Pass1Solution& solution, const Pass2Settings& settings) {
  ScopedFlushToZero flush;
  GatherMixture mixture(solution);
  if (settings.mode == GatherMode::Final && settings.smoothGather) mixture.buildCornerValues();
  if (settings.adaptiveShare) learnGatherShares(scene, mixture);
  return mixture;
}

Pass2RenderResult renderFinalGather(const RenderScene& scene, const Pass1Solution& solution, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress) {
  validate(settings);
  const auto start = std::chrono::steady_clock::now();
  const GatherMixture mixture = buildGatherTables(scene, solution, settings);
  return renderFinalGather(scene, mixture, camera, settings, cancel, progress, start);
}

Pass2RenderResult renderFinalGather(const RenderScene& scene, const GatherMixture& mixture, const Camera& camera,
                                    const Pass2Settings& settings, const CancelToken& cancel,
                                    const ProgressCallback& progress, std::chrono::steady_clock::time_point start) {
  validate(settings);
  const char* method = settings.mode == GatherMode::Final ? "final" : "guided";
  ScopedFlushToZero callerFlush;  // the set-up below; the render loop covers its workers
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const LightSampler lights(scene);
  const GatherTracer tracer(scene, lights, mixture, pinhole, settings);
  const GatherWorker worker(tracer);
  const CameraRenderJob job{
      method,
      "pass2",
      start,
      {{"alpha", settings.adaptiveShare ? std::string("adaptive") : std::to_string(settings.alpha)},
       {"mirrorLight", settings.mirrorLight ? "1" : "0"},
       {"causticStandIn", settings.causticStandIn ? "1" : "0"},
       {"rouletteControlVariate", settings.rouletteControlVariate ? "1" : "0"},
       {"shortRayFactor", std::to_string(settings.shortRayFactor)},
       {"mediumPoints", std::to_string(settings.mediumPoints)},
       {"linkStandInSolidAngle", std::to_string(settings.linkStandInSolidAngle)},
       {"smoothGather", settings.smoothGather && mixture.cornerValues() ? "1" : "0"}}};
  const FilmLayout layout{{"direct", "indirect", "firstpass", "albedo"}, 2, {}};
  return renderCameraImage(settings, layout, worker, job, cancel, progress);
}

}  // namespace twopass
