#include "path_tracer/path_integrator.h"

#include "path_tracer/path_tracer.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"

namespace twopass {
namespace {

class PathWorker final : public PixelWorker {
 public:
  explicit PathWorker(const PathTracer& tracer) : tracer_(tracer) {}
  FilmSample trace(int x, int y, uint32_t sampleIndex) const override {
    const PathSample path = tracer_.trace(x, y, sampleIndex);
    return tracer_.hasMedia() ? toFilmSample(path, {path.volume, path.albedo}) : toFilmSample(path, {path.albedo});
  }

 private:
  const PathTracer& tracer_;
};

}  // namespace

PathRenderResult renderPathTraced(const RenderScene& scene, const Camera& camera, const PathTracerSettings& settings,
                                  const CancelToken& cancel, const ProgressCallback& progress,
                                  std::chrono::steady_clock::time_point start) {
  validateCameraRenderSettings(settings, "path tracer");
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const LightSampler lights(scene);
  const PathTracer tracer(scene, lights, pinhole, settings);
  const PathWorker worker(tracer);
  CameraRenderJob job{"path", "path", start, {}};
  const FilmLayout layout = tracer.hasMedia() ? FilmLayout{{"volume", "albedo"}, 1, {}} : FilmLayout{{"albedo"}, 0, {}};
  return renderCameraImage(settings, layout, worker, job, cancel, progress);
}

}  // namespace twopass
