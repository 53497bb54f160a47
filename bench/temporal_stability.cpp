// Temporal stability of the methods (issue 25; results in bench/TEMPORAL.md): the kitchen's
// animated camera "walk" rendered frame by frame with path, final and firstpass, the two-pass
// methods reading one pass-1 solution, each frame seeded by frameSeed(seed, frame) or by one
// seed for every frame; and a still camera over several seeds. Prints and writes (CSV, chart)
// the flicker figures of bench/temporal_metrics.h, per method, at equal samples per pixel
// with each method's measured time per frame, and scaled to equal time per frame.
//
//   build/bench/temporal_stability [--scene F] [--walk CAMERA] [--still CAMERA] [--frames N]
//       [--seeds N] [--resolution WxH] [--spp-path N] [--spp-final N] [--particles N]
//       [--out DIR] [--keep-frames]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "bench/chart_drawing.h"
#include "bench/temporal_metrics.h"
#include "core/error.h"
#include "image/beauty_rgb.h"
#include "image/image_output.h"
#include "pass1_solution/solution_file.h"
#include "render/render_frames.h"
#include "scene/camera_path.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass::bench {
namespace {

struct Options {
  fs::path scene = fs::path(TWOPASS_SOURCE_DIR) / "scenes/kitchen/kitchen.gltf";
  std::string walk = "walk", still = "doorway";
  int frames = 24, seeds = 8, width = 192, height = 128;
  int sppPath = 8, sppFinal = 8;  // firstpass: its own default
  uint64_t particles = 300000;
  double fps = 24;
  fs::path out = "bench-temporal";
  bool keepFrames = false;
};

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string flag = argv[k];
    if (flag == "--keep-frames") {
      o.keepFrames = true;
      continue;
    }
    if (k + 1 == argc) throw InputError("option " + flag + " needs a value");
    const std::string value = argv[++k];
    if (flag == "--scene") o.scene = value;
    else if (flag == "--walk") o.walk = value;
    else if (flag == "--still") o.still = value;
    else if (flag == "--frames") o.frames = std::stoi(value);
    else if (flag == "--seeds") o.seeds = std::stoi(value);
    else if (flag == "--spp-path") o.sppPath = std::stoi(value);
    else if (flag == "--spp-final") o.sppFinal = std::stoi(value);
    else if (flag == "--particles") o.particles = std::stoull(value);
    else if (flag == "--out") o.out = value;
    else if (flag == "--resolution") {
      const size_t x = value.find('x');
      if (x == std::string::npos) throw InputError("--resolution: expected WxH");
      o.width = std::stoi(value.substr(0, x));
      o.height = std::stoi(value.substr(x + 1));
    } else {
      throw InputError("unknown option " + flag);
    }
  }
  if (o.frames < 3 || o.seeds < 2) throw InputError("--frames needs 3 or more, --seeds 2 or more");
  return o;
}

size_t cameraIndex(const SceneDescription& description, const std::string& name) {
  for (size_t k = 0; k < description.cameras.size(); ++k)
    if (description.cameras[k].name == name) return k;
  throw InputError("no camera '" + name + "' in the scene");
}

// A sequence as rendered: the frames' beauty and the mean render time per frame.
struct Sequence {
  std::vector<RgbImage> frames;
  double secondsPerFrame = 0;
  int spp = 0;
};

Sequence render(const RenderScene& scene, const std::vector<FrameRequest>& frames, const RenderRequest& request,
                const Options& options, const std::string& keepAs) {
  struct Collect final : RenderObserver {
    Sequence sequence;
    const Options* options = nullptr;
    std::string keepAs;
    void frameFinished(size_t frame, FrameResult& result) override {
      sequence.frames.push_back(extractBeautyRgb(result.image, "frame"));
      sequence.secondsPerFrame += result.renderSeconds;
      sequence.spp = result.samplesPerPixel;
      if (options->keepFrames && !keepAs.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, ".%04zu.exr", frame);
        writeImage(result.image, options->out / "frames" / (keepAs + name), {});
      }
    }
  } collect;
  collect.options = &options;
  collect.keepAs = keepAs;
  const CancelToken cancel;
  renderFrames(scene, frames, request, cancel, collect);
  collect.sequence.secondsPerFrame /= double(collect.sequence.frames.size());
  return std::move(collect.sequence);
}

struct Row {
  std::string method, camera, seeding;
  int spp = 0;
  double secondsPerFrame = 0;
  double flicker = 0;            // frameToFrameChange (walk) or temporalNoise (still camera)
  double flickerEqualTime = 0;   // scaled to path's time per frame (noise ~ 1/sqrt(time))
  double correlation = 0;        // noiseCorrelation of successive frames (walk only)
};

// Bars of the equal-time flicker, one group per (camera, seeding), one bar per method.
void drawBars(const std::vector<Row>& rows, const fs::path& path) {
  const int width = 860, height = 480, left = 80, top = 60, bottom = 90, plotH = height - top - bottom;
  OIIO::ImageBuf chart(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT));
  IBA::fill(chart, {1.0f, 1.0f, 1.0f});
  const Colour ink{0.1f, 0.1f, 0.1f}, grid{0.85f, 0.85f, 0.85f};
  double top_value = 0;
  for (const Row& row : rows) top_value = std::max(top_value, row.flickerEqualTime);
  double step = 0.01;  // 1, 2, 5 per decade, at most 8 grid lines
  for (int k = 0; top_value / step > 8; ++k) step *= k % 3 == 1 ? 2.5 : 2;
  const double yMax = std::ceil(top_value / step) * step;
  auto py = [&](double y) { return top + plotH - int(std::lround(y / yMax * plotH)); };
  for (double y = 0; y <= yMax + 1e-9; y += step) {
    IBA::render_line(chart, left, py(y), width - 20, py(y), grid.rgb());
    drawText(chart, left - 8, py(y) + 5, shortNumber(y), 14, ink, IBA::TextAlignX::Right);
  }
  std::vector<std::string> groups;
  for (const Row& row : rows)
    if (std::find(groups.begin(), groups.end(), row.camera + ", " + row.seeding) == groups.end())
      groups.push_back(row.camera + ", " + row.seeding);
  const int groupW = (width - 20 - left) / int(groups.size()), barW = groupW / 5;
  for (size_t g = 0; g < groups.size(); ++g) {
    const int x0 = left + int(g) * groupW + barW / 2;
    int bar = 0;
    for (const char* method : {"path", "final", "firstpass"})
      for (const Row& row : rows) {
        if (row.method != method || row.camera + ", " + row.seeding != groups[g]) continue;
        const int x = x0 + bar * (barW + 6);
        const Colour colour = kMethodColours.at(method);
        IBA::fill(chart, colour.rgb(), OIIO::ROI(x, x + barW, py(row.flickerEqualTime), py(0) + 1));
        char label[32];
        std::snprintf(label, sizeof label, "%.3f", row.flickerEqualTime);
        drawText(chart, x + barW / 2, py(row.flickerEqualTime) - 5, label, 12, ink, IBA::TextAlignX::Center);
        drawText(chart, x + barW / 2, py(0) + 18, method, 13, ink, IBA::TextAlignX::Center);
        ++bar;
      }
    drawText(chart, left + int(g) * groupW + groupW / 2, py(0) + 42, groups[g], 14, ink, IBA::TextAlignX::Center);
  }
  IBA::render_line(chart, left, py(0), width - 20, py(0), ink.rgb());
  drawText(chart, width / 2, 28, "flicker at equal time per frame (lower is steadier)", 18, ink,
           IBA::TextAlignX::Center);
  drawText(chart, width / 2, height - 14,
           "walk: frame-to-frame change where the scene is still; still camera: temporal noise over seeds", 13, ink,
           IBA::TextAlignX::Center);
  writePng(chart, path);
}

int run(int argc, char** argv) {
  const Options o = parseOptions(argc, argv);
  const SceneDescription description = loadGltfScene(o.scene);
  const size_t walk = cameraIndex(description, o.walk), still = cameraIndex(description, o.still);
  const RenderScene scene(description);
  fs::create_directories(o.out / "frames");

  // Pass 1 once, saved: both two-pass methods read this one solution in every frame.
  RenderRequest base;
  base.pass1.particles = o.particles;
  base.seed = 1;
  struct Quiet final : RenderObserver {} quiet;
  const CancelToken cancel;
  const Pass1Solution solution = computePass1(scene, base, cancel, quiet);
  const fs::path solutionFile = o.out / "pass1.tp1";
  saveSolution(solution, solutionFile);
  std::printf("pass 1: %llu particles, %.2f s (computed once, read by every frame of final and firstpass)\n",
              (unsigned long long)solution.statistics.particles, solution.statistics.seconds);

  // The walk: frame f at f / fps, seeded per frame (frameSeed) or by the one seed (a "still"
  // request at the frame's pose keeps the request's seed).
  auto walkFrames = [&](bool perFrameSeed) {
    std::vector<FrameRequest> frames;
    for (int f = 0; f < o.frames; ++f)
      frames.push_back({cameraAt(description, walk, f / o.fps), o.width, o.height,
                        perFrameSeed ? std::optional<int64_t>(f) : std::nullopt});
    return frames;
  };
  std::vector<FrameRequest> stillFrames;
  for (int k = 0; k < o.seeds; ++k) stillFrames.push_back({description.cameras[still], o.width, o.height, k});

  auto requestFor = [&](const std::string& method) {
    RenderRequest request = base;
    request.method = method;
    if (method == "path") request.samplesPerPixel = o.sppPath;
    if (method == "final") request.samplesPerPixel = o.sppFinal;
    if (method != "path") request.pass1File = solutionFile;
    return request;
  };

  const char* const methods[] = {"path", "final", "firstpass"};
  // Each walk twice more with another base seed (pass 1 stays the same): the difference of
  // the two is the noise alone, for noiseCorrelation.
  std::map<std::string, Sequence> walkSeeded, walkOneSeed, stillSeeded, walkSeededAgain, walkOneSeedAgain;
  for (const char* method : methods) {
    const RenderRequest request = requestFor(method);
    RenderRequest again = request;
    again.seed = 2;
    walkSeeded[method] = render(scene, walkFrames(true), request, o, std::string(method));
    walkOneSeed[method] = render(scene, walkFrames(false), request, o, std::string(method) + "-one-seed");
    walkSeededAgain[method] = render(scene, walkFrames(true), again, o, "");
    walkOneSeedAgain[method] = render(scene, walkFrames(false), again, o, "");
    stillSeeded[method] = render(scene, stillFrames, request, o, "");
    std::fprintf(stderr, "%s: %d spp, %.3f s per frame\n", method, walkSeeded[method].spp,
                 walkSeeded[method].secondsPerFrame);
  }

  // Where the walk's scene is still, from the first-pass frames of one seed (jitter only).
  const std::vector<bool> mask = stillPixels(walkOneSeed["firstpass"].frames, 0.02);
  const double maskShare = double(std::count(mask.begin(), mask.end(), true)) / double(mask.size());
  std::printf("still region: %.1f%% of the pixels (first-pass luminance changes < 2%% per frame)\n", 100 * maskShare);

  const double pathTime = walkSeeded["path"].secondsPerFrame;
  std::vector<Row> rows;
  auto add = [&](const std::string& method, const std::string& camera, const std::string& seeding,
                 const Sequence& sequence, double flicker, double correlation) {
    // Noise variance falls as 1/time: at path's time per frame the figure scales by
    // sqrt(t / t_path). The first pass is not noise-limited: shown as measured.
    const double scale = method == "firstpass" ? 1.0 : std::sqrt(sequence.secondsPerFrame / pathTime);
    rows.push_back({method, camera, seeding, sequence.spp, sequence.secondsPerFrame, flicker, flicker * scale,
                    correlation});
  };
  for (const char* method : methods) {
    add(method, "walk", "frameSeed", walkSeeded[method], frameToFrameChange(walkSeeded[method].frames, mask),
        noiseCorrelation(walkSeeded[method].frames, walkSeededAgain[method].frames, mask));
    add(method, "walk", "one seed", walkOneSeed[method], frameToFrameChange(walkOneSeed[method].frames, mask),
        noiseCorrelation(walkOneSeed[method].frames, walkOneSeedAgain[method].frames, mask));
    // The still camera stands at the walk's first pose: the walk's still region serves it too.
    add(method, o.still + " (still)", "over seeds", stillSeeded[method], temporalNoise(stillSeeded[method].frames, mask),
        0);
  }

  std::ofstream csv(o.out / "temporal.csv");
  csv << "method,camera,seeding,spp,seconds_per_frame,flicker,flicker_equal_time,noise_correlation\n";
  std::printf("%-9s %-16s %-10s %4s %8s %8s %10s %8s\n", "method", "camera", "seeding", "spp", "s/frame", "flicker",
              "equal-time", "corr");
  for (const Row& r : rows) {
    std::printf("%-9s %-16s %-10s %4d %8.3f %8.4f %10.4f %8.3f\n", r.method.c_str(), r.camera.c_str(), r.seeding.c_str(),
                r.spp, r.secondsPerFrame, r.flicker, r.flickerEqualTime, r.correlation);
    csv << r.method << ',' << r.camera << ',' << r.seeding << ',' << r.spp << ',' << r.secondsPerFrame << ','
        << r.flicker << ',' << r.flickerEqualTime << ',' << r.correlation << '\n';
  }
  drawBars(rows, o.out / "temporal-chart.png");
  std::printf("wrote %s and %s\n", (o.out / "temporal.csv").c_str(), (o.out / "temporal-chart.png").c_str());
  return 0;
}

}  // namespace
}  // namespace twopass::bench

int main(int argc, char** argv) {
  try {
    return twopass::bench::run(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "temporal_stability: " << error.what() << "\n";
    return 1;
  }
}
