// Pass-1 scaling tables (a plain program, not Google Benchmark: the output is the tables of
// bench/README.md). Measures, on the machine it runs on:
//   1. per scene (Cornell box, caustic stress scene, the repository kitchen, the real country
//      kitchen when present): particles/s, pass-1 rays/s against raw Embree rtcIntersect1
//      rays/s on the same geometry, elements, leaves, links and bytes;
//   2. Cornell box, growing particle count;
//   3. Cornell box with every triangle tessellated into n x n, fixed particles.
//   4. (--threads-table only) the real country kitchen at 1 and 2 threads: where pass 1's
//      time goes, phase by phase, and the speedup.
// Run: build/bench_pass1 [--quick] [--kitchen PATH] [--threads-table PARTICLES...]
//   --quick: smaller particle counts (a smoke run, not the README numbers).
//   --threads-table: only table 4, at each particle count given (e.g. 1000000 4000000).
#include <embree3/rtcore.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "pass1_hmcr/pass1_solver.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double residentMegabytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / 1e6;
}

double peakResidentMegabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1e3;  // kB on Linux
}

// Raw Embree on the scene's triangles, no shading: incoherent rays (origins uniform in the
// bounds, directions uniform on the sphere), like bench_rays.cpp's ceiling measurement.
double rawEmbreeRaysPerSecond(const SceneDescription& description) {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const TriangleGeometry& g = description.geometry;
  auto* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), g.positions.size()));
  for (size_t i = 0; i < g.positions.size(); ++i) std::memcpy(vertices + 3 * i, &g.positions[i].x, 3 * sizeof(float));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), g.triangleCount()));
  std::copy(g.indices.begin(), g.indices.end(), indices);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);
  const Bounds3 bounds = description.bounds();
  constexpr uint64_t kRays = 4 << 20;
  std::atomic<uint64_t> hits{0};
  const double start = now();
  tbb::parallel_for(tbb::blocked_range<uint64_t>(0, kRays, 4096), [&](const tbb::blocked_range<uint64_t>& range) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    uint64_t local = 0;
    for (uint64_t i = range.begin(); i != range.end(); ++i) {
      RandomStream random(7, i, 0);
      const Vec2 a = random.next2D(), b = random.next2D();
      const Vec3 origin = bounds.lower + bounds.diagonal() * Vec3(a.x, a.y, b.x);
      const float z = 1 - 2 * b.y, r = std::sqrt(std::max(0.0f, 1 - z * z)), phi = 2 * kPi * random.next1D();
      RTCRayHit rayhit{};
      rayhit.ray.org_x = origin.x, rayhit.ray.org_y = origin.y, rayhit.ray.org_z = origin.z;
      rayhit.ray.dir_x = r * std::cos(phi), rayhit.ray.dir_y = r * std::sin(phi), rayhit.ray.dir_z = z;
      rayhit.ray.tfar = kInfinity;
      rayhit.ray.mask = ~0u;
      rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rayhit);
      local += rayhit.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    }
    hits += local;
  });
  const double seconds = now() - start;
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return double(kRays) / seconds;
}

// Every triangle split into n x n smaller ones (a quad of two triangles into n x n quads),
// attributes interpolated, objects keeping their triangles in order.
SceneDescription tessellated(const SceneDescription& in, int n) {
  if (n <= 1) return in;
  SceneDescription out = in;
  TriangleGeometry& g = out.geometry;
  const TriangleGeometry& src = in.geometry;
  g.positions.clear(), g.normals.clear(), g.uvs.clear(), g.indices.clear(), g.materialIds.clear(), g.objectIds.clear();
  for (size_t t = 0; t < src.triangleCount(); ++t) {
    const uint32_t* v = &src.indices[3 * t];
    const uint32_t base = uint32_t(g.positions.size());
    // Vertex (i, j) of the barycentric grid, i + j <= n, row-major by i.
    auto at = [&](int i, int j) { return base + uint32_t(i * (n + 1) - i * (i - 1) / 2 + j); };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n - i; ++j) {
        const float b1 = float(i) / float(n), b2 = float(j) / float(n), b0 = 1 - b1 - b2;
        g.positions.push_back(src.positions[v[0]] * b0 + src.positions[v[1]] * b1 + src.positions[v[2]] * b2);
        if (!src.normals.empty())
          g.normals.push_back(normalize(src.normals[v[0]] * b0 + src.normals[v[1]] * b1 + src.normals[v[2]] * b2));
        if (!src.uvs.empty()) g.uvs.push_back(src.uvs[v[0]] * b0 + src.uvs[v[1]] * b1 + src.uvs[v[2]] * b2);
      }
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
      g.indices.insert(g.indices.end(), {a, b, c});
      g.materialIds.push_back(src.materialIds[t]);
      g.objectIds.push_back(src.objectIds[t]);
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n - i; ++j) {
        emit(at(i, j), at(i + 1, j), at(i, j + 1));
        if (j + 1 < n - i) emit(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
  }
  const uint32_t factor = uint32_t(n * n);
  for (SceneObject& o : out.objects) o.firstTriangle *= factor, o.triangleCount *= factor;
  return out;
}

struct Measurement {
  size_t triangles = 0, patches = 0;
  double buildSeconds = 0;
  Pass1Statistics stats;
  size_t elements = 0, leaves = 0, links = 0, bytes = 0;
  double residentGrowthMb = 0;
  double cornerSeconds = 0;  // computeCornerValues(): what smooth shading costs per image
};

Measurement runPass1(const SceneDescription& description, uint64_t particles) {
  Measurement m;
  const double residentBefore = residentMegabytes();
  const double start = now();
  const RenderScene scene{SceneDescription(description)};
  m.buildSeconds = now() - start;
  Pass1Settings settings;
  settings.particles = particles;
  const Pass1Solution solution = solvePass1(scene, settings);
  m.triangles = description.geometry.triangleCount();
  m.patches = solution.hierarchy.patches().size();
  m.stats = solution.statistics;
  m.elements = solution.hierarchy.elements().size();
  m.leaves = solution.leafCount();
  m.links = solution.links.size();
  m.bytes = solution.bytesUsed();
  m.residentGrowthMb = residentMegabytes() - residentBefore;  // scene + solution, alive here
  const double cornerStart = now();
  const CornerValues corners = solution.computeCornerValues();
  m.cornerSeconds = now() - cornerStart;
  return m;
}

// Table 4's row: one solve at `threads` threads, its phases (Pass1Statistics) in seconds.
void printPhaseRow(const RenderScene& scene, uint64_t particles, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  Pass1Settings settings;
  settings.particles = particles;
  const Pass1Solution solution = solvePass1(scene, settings);
  const Pass1Statistics& s = solution.statistics;
  for (const int kind : {0, 1, 2}) {
    const Pass1PhaseSeconds& t = kind == 0 ? s.wallSeconds : kind == 1 ? s.cpuSeconds : s.callerCpuSeconds;
    const double total = kind == 0 ? s.seconds : t.setup + t.tracing + t.sources + t.records + t.links + t.pushPull + t.finish;
    std::printf("| %.2fM | %d | %s | %u | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %zu | %zu |\n",
                double(particles) / 1e6, threads, kind == 0 ? "wall" : kind == 1 ? "CPU" : "caller CPU", s.iterations,
                t.setup, t.tracing, t.sources,
                t.records, t.links, t.pushPull, total, solution.hierarchy.elements().size(), solution.links.size());
  }
  std::fflush(stdout);
}

int threadsTable(const std::filesystem::path& kitchen, const std::vector<uint64_t>& counts) {
  if (!std::filesystem::exists(kitchen)) {
    std::printf("country kitchen skipped: %s not found\n", kitchen.c_str());
    return 0;
  }
  const RenderScene scene{loadGltfScene(kitchen)};
  std::printf("## Country kitchen, 1 and 2 threads (seconds)\n\n");
  std::printf("| particles | threads | time | iterations | before first particle | tracing | shooting tables | "
              "records | links | push-pull | pass 1 | elements | links |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (uint64_t particles : counts)
    for (int threads : {1, 2}) printPhaseRow(scene, particles, threads);
  return 0;
}

std::string mega(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2fM", v / 1e6);
  return buffer;
}

void printRow(const char* label, const Measurement& m, double rawRays) {
  std::printf("| %s | %zu | %zu | %s | %u | %.2f | %s | %s | %.2f | %s | %zu | %zu | %zu | %.1f | %.0f | %.2f |\n", label,
              m.triangles, m.patches, mega(double(m.stats.particles)).c_str(), m.stats.iterations, m.stats.seconds,
              mega(double(m.stats.particles) / m.stats.seconds).c_str(),
              mega(double(m.stats.rays) / m.stats.seconds).c_str(), double(m.stats.rays) / double(m.stats.particles),
              rawRays > 0 ? mega(rawRays).c_str() : "-", m.elements, m.leaves, m.links, double(m.bytes) / 1e6,
              m.residentGrowthMb, m.cornerSeconds);
  std::fflush(stdout);
}

void printHeader() {
  std::printf("| scene | triangles | patches | particles | iterations | pass-1 s | particles/s | pass-1 rays/s | "
              "rays/particle | raw Embree rays/s | elements | leaves | links | solution MB | RSS growth MB | corner table s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

}  // namespace
}  // namespace twopass

int main(int argc, char** argv) {
  using namespace twopass;
  bool quick = false, threadsOnly = false;
  std::vector<uint64_t> threadCounts;
  std::filesystem::path kitchen = "/work/shared/scenes/country-kitchen/kitchen.glb";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[i], "--kitchen") == 0 && i + 1 < argc) kitchen = argv[++i];
    else if (std::strcmp(argv[i], "--threads-table") == 0) threadsOnly = true;
    else if (threadsOnly && std::strtoull(argv[i], nullptr, 10) > 0) threadCounts.push_back(std::strtoull(argv[i], nullptr, 10));
    else {
      std::fprintf(stderr, "usage: bench_pass1 [--quick] [--kitchen PATH] [--threads-table PARTICLES...]\n");
      return 1;
    }
  }
  if (threadsOnly) {
    try {
      return threadsTable(kitchen, threadCounts.empty() ? std::vector<uint64_t>{1'000'000} : threadCounts);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_pass1: %s\n", e.what());
      return 1;
    }
  }
  const std::filesystem::path root = TWOPASS_SOURCE_DIR;
  const uint64_t sceneParticles = quick ? 250'000 : 1'000'000;
  try {
    std::printf("## Scenes, %s particles\n\n", mega(double(sceneParticles)).c_str());
    printHeader();
    struct Named {
      const char* label;
      std::filesystem::path file;
    };
    const Named scenes[] = {{"cornell-box", root / "scenes/cornell-box/cornell-box.gltf"},
                            {"stress/caustic", root / "scenes/stress/caustic/caustic.gltf"},
                            {"kitchen (repository)", root / "scenes/kitchen/kitchen.gltf"},
                            {"country-kitchen (real)", kitchen}};
    for (const Named& s : scenes) {
      if (!std::filesystem::exists(s.file)) {
        std::printf("| %s | skipped: %s not found |\n", s.label, s.file.c_str());
        continue;
      }
      const double loadStart = now();
      const SceneDescription description = loadGltfScene(s.file);
      const double loadSeconds = now() - loadStart;
      const double raw = rawEmbreeRaysPerSecond(description);
      const Measurement m = runPass1(description, sceneParticles);
      printRow(s.label, m, raw);
      std::fprintf(stderr, "%s: load %.2f s, RenderScene build %.2f s, peak RSS so far %.0f MB\n", s.label, loadSeconds,
                   m.buildSeconds, peakResidentMegabytes());
    }

    const SceneDescription cornell = loadGltfScene(root / "scenes/cornell-box/cornell-box.gltf");
    const double cornellRaw = rawEmbreeRaysPerSecond(cornell);
    std::printf("\n## Cornell box, growing particle count\n\n");
    printHeader();
    const std::vector<uint64_t> counts =
        quick ? std::vector<uint64_t>{250'000, 1'000'000} : std::vector<uint64_t>{250'000, 1'000'000, 4'000'000, 16'000'000};
    for (uint64_t particles : counts) printRow("cornell-box", runPass1(cornell, particles), cornellRaw);

    const uint64_t tessellationParticles = quick ? 250'000 : 1'000'000;
    std::printf("\n## Cornell box, every triangle tessellated n x n, %s particles\n\n",
                mega(double(tessellationParticles)).c_str());
    printHeader();
    for (int n : quick ? std::vector<int>{1, 4} : std::vector<int>{1, 4, 16, 64}) {
      const SceneDescription scene = tessellated(cornell, n);
      const std::string label = "cornell n=" + std::to_string(n);
      printRow(label.c_str(), runPass1(scene, tessellationParticles), rawEmbreeRaysPerSecond(scene));
    }
    std::printf("\npeak RSS %.0f MB\n", peakResidentMegabytes());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_pass1: %s\n", e.what());
    return 1;
  }
  return 0;
}
