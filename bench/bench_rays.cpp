// Ray throughput: the path tracer's rays per second against raw Embree rtcIntersect1 on
// the same scene and machine (the ceiling), and the path tracer's samples per second on the
// Cornell box at 256x256. Run: build/bench_rays [--benchmark_filter=...]
// Scenes: TWOPASS_BENCH_SCENE overrides the default Cornell box.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdlib>

#include "core/rng.h"
#include "path_tracer/path_integrator.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

std::filesystem::path benchScene() {
  if (const char* env = std::getenv("TWOPASS_BENCH_SCENE")) return env;
  return std::filesystem::path(TWOPASS_SOURCE_DIR) / "scenes" / "cornell-box" / "cornell-box.gltf";
}

const SceneDescription& loadedScene() {
  static const SceneDescription scene = loadGltfScene(benchScene());
  return scene;
}

// A bare Embree scene built the same way RenderScene builds its own, without any shading.
struct RawEmbree {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  explicit RawEmbree(const SceneDescription& description) {
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const auto& g = description.geometry;
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), g.positions.size()));
    for (size_t i = 0; i < g.positions.size(); ++i) {
      vertices[3 * i] = g.positions[i].x;
      vertices[3 * i + 1] = g.positions[i].y;
      vertices[3 * i + 2] = g.positions[i].z;
    }
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(unsigned), g.triangleCount()));
    std::copy(g.indices.begin(), g.indices.end(), indices);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
  }
  ~RawEmbree() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};

// Incoherent rays like a path tracer's secondary rays: origins uniform in the bounds,
// directions uniform on the sphere.
RTCRayHit makeRay(const Bounds3& bounds, uint64_t index) {
  RandomStream random(7, index, 0);
  const Vec2 a = random.next2D();
  const Vec2 b = random.next2D();
  const Vec3 origin = bounds.lower + bounds.diagonal() * Vec3(a.x, a.y, b.x);
  const float z = 1 - 2 * b.y;
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  const float phi = 2 * kPi * random.next1D();
  RTCRayHit rayhit{};
  rayhit.ray.org_x = origin.x;
  rayhit.ray.org_y = origin.y;
  rayhit.ray.org_z = origin.z;
  rayhit.ray.dir_x = r * std::cos(phi);
  rayhit.ray.dir_y = r * std::sin(phi);
  rayhit.ray.dir_z = z;
  rayhit.ray.tfar = kInfinity;
  rayhit.ray.mask = ~0u;
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  return rayhit;
}

void BM_RawEmbreeIntersect1(benchmark::State& state) {
  const SceneDescription& description = loadedScene();
  RawEmbree raw(description);
  const Bounds3 bounds = description.bounds();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
  constexpr uint64_t kRaysPerIteration = 1 << 20;
  std::atomic<uint64_t> hits{0};
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<uint64_t>(0, kRaysPerIteration, 4096), [&](const auto& range) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      uint64_t localHits = 0;
      for (uint64_t i = range.begin(); i != range.end(); ++i) {
        RTCRayHit rayhit = makeRay(bounds, i);
        rtcIntersect1(raw.scene, &context, &rayhit);
        localHits += rayhit.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
      hits += localHits;
    });
  }
  state.counters["rays/s"] = benchmark::Counter(double(state.iterations() * kRaysPerIteration), benchmark::Counter::kIsRate);
  state.counters["hit fraction"] = double(hits.load()) / double(state.iterations() * kRaysPerIteration);
}
BENCHMARK(BM_RawEmbreeIntersect1)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PathTracer256(benchmark::State& state) {
  const RenderScene scene{SceneDescription(loadedScene())};
  const Camera camera = selectCamera(scene.description(), "");
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
  PathTracerSettings settings;
  settings.width = 256;
  settings.height = 256;
  settings.samplesPerPixel = 16;
  CancelToken cancel;
  uint64_t rays = 0;
  uint64_t samples = 0;
  for (auto _ : state) {
    const PathRenderResult result = renderPathTraced(scene, camera, settings, cancel, nullptr);
    rays += result.raysTraced;
    samples += uint64_t(settings.width) * settings.height * result.samplesPerPixel;
  }
  state.counters["samples/s"] = benchmark::Counter(double(samples), benchmark::Counter::kIsRate);
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PathTracer256)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace twopass

BENCHMARK_MAIN();
