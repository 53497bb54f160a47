// Speed against accuracy: renders one view with every method (firstpass, final, guided, path)
// at a series of wall-clock budgets, compares each image with a converged path-traced
// reference, and writes <name>.csv, <name>-chart.png (relative MSE against wall time, log-log,
// one curve per method) and <name>-sheet.png (the reference and every method's image but path's
// at the largest budget, their errors below them).
//
//   build-chart/speed_accuracy SCENE [--camera C] [--resolution WxH] [--budgets 1,2,4,8]
//       [--reference FILE | --reference-spp N] [--pass1-share S] [--out DIR] [--name NAME]
//       [--methods firstpass,final,guided,path] [--seed N] [--seeds K]
// (--methods may add radiosity and photonmap, the lecture's baselines.)
//
// With --seeds K every point is rendered K times, with seeds N .. N + K - 1; the CSV and the
// chart give the means and the standard error of the mean relative MSE (error bars). Each
// seed renders every method of a budget before the next seed (the machine's speed drifts).
//
// Every render goes through the method layer as `twopass render --time` does
// (render/render_frames.h): two-pass budgets are split between the passes as TwoPassBudget
// says (render/two_pass_budget.h; --pass1-share overrides pass 1's share), and the first-pass
// method spends the whole budget on pass 1. The reference is cached in
// bench/cache/<scene>-<camera>-<W>x<H>-<spp>spp.exr (git-ignored) unless --reference is given;
// its metadata names the scene file (path, size, modification time), the camera and the spp,
// and a cached file that names another is rendered again.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <type_traits>

#include "core/error.h"
#include "image/display_transform.h"
#include "image/image_compare.h"
#include "image/image_output.h"
#include "bench/chart_drawing.h"
#include "render/render_frames.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;
using namespace twopass::bench;

constexpr uint64_t kReferenceSeed = 987654321;  // independent of the measured renders' noise

struct Options {
  fs::path scene;
  std::string camera;
  int width = 160, height = 90;
  std::vector<double> budgets{1, 2, 4, 8, 16};
  fs::path reference;
  int referenceSpp = 2048;
  double pass1Share = 0;  // 0: as twopass render (final 0.25, guided 0.1)
  fs::path outDir = fs::path(TWOPASS_SOURCE_DIR) / "bench" / "charts";
  std::string name;
  uint64_t seed = 1;
  int seeds = 1;
  std::vector<std::string> methods{"firstpass", "final", "guided", "path"};
  fs::path redraw;  // a CSV this program wrote: draw its chart again, render nothing
};

const char* const kUsage =
    "usage: speed_accuracy SCENE [--camera C] [--resolution WxH] [--budgets 1,2,4,8]\n"
    "         [--reference FILE | --reference-spp N] [--pass1-share S] [--out DIR] [--name NAME]\n"
    "         [--methods firstpass,final,guided,path,radiosity,photonmap] [--seed N] [--seeds K]\n"
    "Renders SCENE with every method at each wall-clock budget (seconds), compares each image with a\n"
    "path-traced reference (cached in bench/cache unless --reference is given) and writes NAME.csv,\n"
    "NAME-chart.png and NAME-sheet.png to DIR (default bench/charts). Defaults: 160x90, budgets\n"
    "1,2,4,8,16, reference 2048 spp, seed 1, one seed per point. --redraw draws a CSV's chart again.\n";


// A whole-string number for an option, or an error naming the option.
template <typename T>
T numberFor(const std::string& option, const std::string& text) {
  if constexpr (std::is_unsigned_v<T>) {
    if (!text.empty() && text[0] == '-') throw InputError(option + " wants a number of at least 0, got '" + text + "'");
  }
  std::istringstream in(text);
  T value{};
  if (!(in >> value) || !in.eof() || (std::is_floating_point_v<T> && !std::isfinite(double(value))))
    throw InputError(option + " wants a number, got '" + text + "'");
  return value;
}

// The measurements of a CSV written below (its columns in that order).
std::vector<Measurement> readMeasurements(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + path.string());
  std::vector<Measurement> results;
  std::string line;
  std::getline(in, line);  // the header
  for (int row = 2; std::getline(in, line); ++row) {
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    if (cells.size() != 11) throw InputError(path.string() + ":" + std::to_string(row) + ": wants 11 columns");
    Measurement m;
    m.method = cells[0];
    m.budget = numberFor<double>("budget_s", cells[1]), m.wall = numberFor<double>("wall_s", cells[2]);
    m.pass1 = numberFor<double>("pass1_s", cells[3]), m.spp = numberFor<int>("spp", cells[4]);
    m.error.relativeMse = numberFor<double>("rel_mse", cells[5]), m.error.rmse = numberFor<double>("rmse", cells[6]);
    m.error.meanRelativeBias = numberFor<double>("mean_rel_bias", cells[7]);
    m.particles = numberFor<uint64_t>("pass1_particles", cells[8]), m.seeds = numberFor<int>("seeds", cells[9]);
    m.relativeMseStdErr = numberFor<double>("rel_mse_stderr", cells[10]);
    results.push_back(m);
  }
  return results;
}

Options parseOptions(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (arg == "--camera") options.camera = value();
    else if (arg == "--resolution") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &options.width, &options.height) != 2 || options.width <= 0 ||
          options.height <= 0)
        throw InputError("--resolution wants WxH, got " + v);
    } else if (arg == "--budgets") {
      options.budgets.clear();
      std::stringstream list(value());
      for (std::string item; std::getline(list, item, ',');)
        options.budgets.push_back(numberFor<double>("--budgets", item));
      if (options.budgets.empty() || *std::min_element(options.budgets.begin(), options.budgets.end()) <= 0)
        throw InputError("--budgets wants positive seconds, e.g. 1,2,4");
    } else if (arg == "--reference") options.reference = value();
    else if (arg == "--reference-spp") {
      options.referenceSpp = numberFor<int>(arg, value());
      if (options.referenceSpp < 1) throw InputError("--reference-spp wants at least 1");
    } else if (arg == "--pass1-share") options.pass1Share = numberFor<double>(arg, value());
    else if (arg == "--out") options.outDir = value();
    else if (arg == "--name") options.name = value();
    else if (arg == "--seed") options.seed = numberFor<uint64_t>(arg, value());
    else if (arg == "--seeds") {
      options.seeds = numberFor<int>(arg, value());
      if (options.seeds < 1 || options.seeds > 100) throw InputError("--seeds wants 1 to 100");
    }
    else if (arg == "--redraw") options.redraw = value();
    else if (arg == "--methods") {
      options.methods.clear();
      std::stringstream list(value());
      for (std::string item; std::getline(list, item, ',');) {
        if (std::find(std::begin(kMethods), std::end(kMethods), item) == std::end(kMethods))
          throw InputError("unknown method " + item + " (firstpass, final, guided, path, radiosity, photonmap)");
        options.methods.push_back(item);
      }
    }
    else if (!arg.empty() && arg[0] == '-') throw InputError("unknown option " + arg);
    else options.scene = arg;
  }
  if (!options.redraw.empty()) {
    if (options.name.empty()) options.name = options.redraw.stem().string();
    return options;
  }
  if (options.scene.empty()) throw InputError(std::string("no scene given\n") + kUsage);
  if (options.pass1Share < 0 || options.pass1Share >= 1) throw InputError("--pass1-share must be in (0, 1)");
  // (0 is the unset default: each method's own share.)
  if (options.name.empty()) options.name = options.scene.stem().string();
  return options;
}



// The mean of one point's renders with different seeds (spp and particles rounded).
Measurement averaged(const std::vector<Measurement>& runs) {
  Measurement mean = runs.front();
  const double n = double(runs.size());
  double wall = 0, pass1 = 0, spp = 0, particles = 0, mse = 0, rmse = 0, bias = 0, squares = 0;
  for (const Measurement& m : runs) {
    wall += m.wall, pass1 += m.pass1, spp += m.spp, particles += double(m.particles);
    mse += m.error.relativeMse, rmse += m.error.rmse, bias += m.error.meanRelativeBias;
    squares += m.error.relativeMse * m.error.relativeMse;
  }
  mean.seeds = int(runs.size());
  mean.wall = wall / n, mean.pass1 = pass1 / n, mean.spp = int(std::lround(spp / n));
  mean.particles = uint64_t(std::llround(particles / n));
  mean.error.relativeMse = mse / n, mean.error.rmse = rmse / n, mean.error.meanRelativeBias = bias / n;
  if (runs.size() > 1) {
    const double variance = std::max(0.0, (squares - mse * mse / n) / (n - 1));
    mean.relativeMseStdErr = std::sqrt(variance / n);
  }
  return mean;
}

struct View {
  const RenderScene& scene;
  const Camera& camera;
  const Options& options;
};

// One frame of `view` through the method layer, as `twopass render` would render it.
FrameResult renderThroughMethodLayer(const View& view, RenderRequest request) {
  const FrameRequest frame{view.camera, view.options.width, view.options.height, std::nullopt};
  const CancelToken cancel;
  struct Keep final : RenderObserver {
    FrameResult result;
    void frameFinished(size_t, FrameResult& r) override { result = std::move(r); }
  } keep;
  renderFrames(view.scene, std::span<const FrameRequest>(&frame, 1), request, cancel, keep);
  return std::move(keep.result);
}

// One render with `method` under `budget` seconds, as `twopass render --time`; `image`
// receives the picture.
Measurement measure(const View& view, const std::string& method, double budget, RenderedImage& image) {
  RenderRequest request;
  request.method = method;
  request.timeBudgetSeconds = budget;
  request.seed = view.options.seed;
  // The first-pass and radiosity images keep their fixed sample count (they have no noise of
  // their own); the others draw what the time allows.
  if (method != "firstpass" && method != "radiosity") request.samplesPerPixel = 0;
  if (view.options.pass1Share > 0) request.pass1TimeShare = view.options.pass1Share;
  FrameResult result = renderThroughMethodLayer(view, request);
  Measurement m;
  m.method = method;
  m.budget = budget;
  m.wall = result.wallSeconds;
  m.pass1 = result.pass1.seconds;
  m.particles = result.pass1.particles;
  m.spp = result.samplesPerPixel;
  image = std::move(result.image);
  return m;
}

// What identifies a reference: the scene file (path, size, modification time), the camera and
// the sample count. Written into the cached EXR's metadata and checked when it is read again,
// so that two scenes with the same file name and camera name (scenes/kitchen/kitchen.gltf and
// a kitchen.glb elsewhere) or an edited scene never reuse another's reference.
std::vector<std::pair<std::string, std::string>> referenceIdentity(const View& view) {
  const Options& o = view.options;
  const fs::path scene = fs::weakly_canonical(fs::absolute(o.scene));
  std::error_code error;
  const auto bytes = fs::file_size(scene, error);
  const auto modified = fs::last_write_time(scene, error);
  return {{"method", "path"},
          {"spp", std::to_string(o.referenceSpp)},
          {"scene", scene.string()},
          {"camera", view.camera.name},
          {"sceneBytes", std::to_string(bytes)},
          {"sceneModified", std::to_string(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                               std::chrono::file_clock::to_sys(modified).time_since_epoch())
                                               .count())}};
}

// Empty when the cached image fits; otherwise what does not. Keys the file lacks (caches
// primed with `twopass render`, which writes method, spp, scene and camera) are not checked.
std::string referenceMismatch(const RenderedImage& cached, const View& view) {
  const Options& o = view.options;
  if (cached.width != o.width || cached.height != o.height)
    return "it is " + std::to_string(cached.width) + "x" + std::to_string(cached.height);
  for (const auto& [key, wanted] : referenceIdentity(view)) {
    for (const auto& [cachedKey, value] : cached.metadata) {
      if (cachedKey != key) continue;
      std::error_code error;  // an unreadable path in the metadata is just another scene
      const bool same = key == "scene" ? fs::weakly_canonical(fs::path(value), error) == fs::path(wanted) : value == wanted;
      if (!same) return "its " + key + " is '" + value + "', not '" + wanted + "'";
    }
  }
  return {};
}

RenderedImage obtainReference(const View& view) {
  const Options& o = view.options;
  if (!o.reference.empty()) return readImage(o.reference);
  const fs::path cache = fs::path(TWOPASS_SOURCE_DIR) / "bench" / "cache" /
                         (o.scene.stem().string() + "-" + (view.camera.name.empty() ? "camera" : view.camera.name) +
                          "-" + std::to_string(o.width) + "x" + std::to_string(o.height) + "-" +
                          std::to_string(o.referenceSpp) + "spp.exr");
  if (fs::exists(cache)) {
    RenderedImage cached = readImage(cache);
    const std::string mismatch = referenceMismatch(cached, view);
    if (mismatch.empty()) {
      std::cerr << "reference: " << cache.string() << " (cached)\n";
      return cached;
    }
    std::cerr << "reference: the cached " << cache.string() << " is another reference (" << mismatch
              << "): rendering this one over it\n";
  }
  std::cerr << "reference: rendering " << o.referenceSpp << " spp path-traced...\n";
  RenderRequest request;
  request.method = "path";
  request.samplesPerPixel = o.referenceSpp;
  request.seed = kReferenceSeed;
  FrameResult result = renderThroughMethodLayer(view, request);
  std::cerr << "reference: " << result.renderSeconds << " s -> " << cache.string() << "\n";
  for (auto& entry : referenceIdentity(view)) {
    auto same = std::find_if(result.image.metadata.begin(), result.image.metadata.end(),
                             [&](const auto& m) { return m.first == entry.first; });
    if (same != result.image.metadata.end()) same->second = entry.second;
    else result.image.metadata.push_back(entry);
  }
  fs::create_directories(cache.parent_path());
  writeImage(result.image, cache, {});
  return std::move(result.image);
}

int run(int argc, char** argv) {
  const Options options = parseOptions(argc, argv);
  if (!options.redraw.empty()) {
    drawChart(readMeasurements(options.redraw),
              options.name + ", " + std::to_string(options.width) + "x" + std::to_string(options.height),
              options.outDir / (options.name + "-chart.png"));
    std::cerr << "wrote " << options.name << "-chart.png\n";
    return 0;
  }
  const SceneDescription description = loadGltfScene(options.scene);
  const Camera camera = selectCamera(description, options.camera);
  const RenderScene scene(description);
  const View view{scene, camera, options};
  const RenderedImage reference = obtainReference(view);
  if (reference.width != options.width || reference.height != options.height)
    throw InputError("the reference is " + std::to_string(reference.width) + "x" + std::to_string(reference.height) +
                     ", the renders " + std::to_string(options.width) + "x" + std::to_string(options.height));
  fs::create_directories(options.outDir);

  std::vector<Measurement> results;
  // The sheet's images: every method's but the path tracer's, at the largest budget.
  std::map<std::string, RenderedImage> sheetImages;
  double sheetBudget = 0;
  std::printf("%-9s %8s %8s %8s %6s %10s %10s %10s\n", "method", "budget_s", "wall_s", "pass1_s", "spp", "rel_mse",
              "rmse", "rel_bias");
  // Seeds outside, methods inside: this machine's speed drifts by tens of per cent over
  // minutes, and a slow stretch should fall on every method of a budget alike, not on one
  // method's seeds.
  for (double budget : options.budgets) {
    std::vector<std::vector<Measurement>> runs(options.methods.size());
    std::vector<RenderedImage> images(options.methods.size());  // the first seed's, for the sheet
    for (int k = 0; k < options.seeds; ++k)
      for (size_t i = 0; i < options.methods.size(); ++i) {
        const std::string& method = options.methods[i];
        Options seeded = options;
        seeded.seed = options.seed + uint64_t(k);
        RenderedImage render;
        Measurement run = measure(View{scene, camera, seeded}, method, budget, render);
        run.error = compareImages(render, reference);
        std::printf("%-9s %8.2f %8.3f %8.3f %6d %10.3e %10.3e %+10.4f", method.c_str(), budget, run.wall, run.pass1,
                    run.spp, run.error.relativeMse, run.error.rmse, run.error.meanRelativeBias);
        std::printf(options.seeds > 1 ? "  (seed %llu)\n" : "\n", static_cast<unsigned long long>(seeded.seed));
        std::fflush(stdout);
        runs[i].push_back(run);
        if (k == 0) images[i] = std::move(render);
      }
    for (size_t i = 0; i < options.methods.size(); ++i) {
      const Measurement m = averaged(runs[i]);
      if (options.seeds > 1)
        std::printf("%-9s %8.2f mean of %d: relative MSE %.3e +- %.1e\n", m.method.c_str(), budget, m.seeds,
                    m.error.relativeMse, m.relativeMseStdErr);
      results.push_back(m);
      if (budget >= sheetBudget && m.method != "path") sheetImages[m.method] = std::move(images[i]);
    }
    sheetBudget = std::max(sheetBudget, budget);
  }

  const fs::path csv = options.outDir / (options.name + ".csv");
  std::ofstream out(csv);
  out << "method,budget_s,wall_s,pass1_s,spp,rel_mse,rmse,mean_rel_bias,pass1_particles,seeds,rel_mse_stderr\n";
  for (const Measurement& m : results)
    out << m.method << ',' << m.budget << ',' << m.wall << ',' << m.pass1 << ',' << m.spp << ','
        << m.error.relativeMse << ',' << m.error.rmse << ',' << m.error.meanRelativeBias << ',' << m.particles << ','
        << m.seeds << ',' << m.relativeMseStdErr << '\n';
  out.close();
  if (!out) throw SystemError("cannot write " + csv.string());

  // Equal-budget ratios against the path tracer: the project's targets are final >= 4x and guided >= 2x.
  for (double budget : options.budgets) {
    std::map<std::string, double> error;
    for (const Measurement& m : results)
      if (m.budget == budget) error[m.method] = m.error.relativeMse;
    if (!error.count("path")) continue;
    std::printf("budget %g s:", budget);
    for (const char* method : {"final", "guided", "firstpass"})
      if (error.count(method)) std::printf(" path/%s %.2fx", method, error["path"] / error[method]);
    std::printf("\n");
  }

  const std::string title = options.name + ", " + std::to_string(options.width) + "x" +
                            std::to_string(options.height);
  drawChart(results, title, options.outDir / (options.name + "-chart.png"));
  // The reference, then each method of --methods but path (in --methods' order) with its
  // error below it.
  const std::string b = shortNumber(sheetBudget) + " s";
  std::vector<SheetPanel> images{{"reference", encodeForDisplay(reference, {})}};
  std::vector<SheetPanel> errors{{"", {}}};
  for (const std::string& method : options.methods) {
    const auto image = sheetImages.find(method);
    if (image == sheetImages.end()) continue;
    images.push_back({method + ", " + b, encodeForDisplay(image->second, {})});
    errors.push_back({"|" + method + " - ref| / ref, 1e-3..1", errorFalseColour(image->second, reference)});
  }
  drawSheet({images, errors}, options.width, options.height, options.outDir / (options.name + "-sheet.png"));
  std::cerr << "wrote " << csv.string() << ", " << options.name << "-chart.png, " << options.name << "-sheet.png\n";
  return 0;
}

}  // namespace
}  // namespace twopass

int main(int argc, char** argv) {
  try {
    return twopass::run(argc, argv);
  } catch (const twopass::InputError& e) {
    std::cerr << "speed_accuracy: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "speed_accuracy: " << e.what() << "\n";
    return 2;
  }
}
