// Speed against accuracy: renders one view with every method (firstpass, final, guided, path)
// at a series of wall-clock budgets, compares each image with a converged path-traced
// reference, and writes <name>.csv, <name>-chart.png (relative MSE against wall time, log-log,
// one curve per method) and <name>-sheet.png (first pass | final | reference | error of final).
//
//   build-chart/speed_accuracy SCENE [--camera C] [--resolution WxH] [--budgets 1,2,4,8]
//       [--reference FILE | --reference-spp N] [--pass1-share S] [--out DIR] [--name NAME]
//       [--methods firstpass,final,guided,path] [--seed N] [--seeds K]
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
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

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
#include "render/render_frames.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
namespace IBA = OIIO::ImageBufAlgo;

const char* const kMethods[] = {"firstpass", "final", "guided", "path"};
constexpr uint64_t kReferenceSeed = 987654321;  // independent of the measured renders' noise
const std::string kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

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
};

const char* const kUsage =
    "usage: speed_accuracy SCENE [--camera C] [--resolution WxH] [--budgets 1,2,4,8]\n"
    "         [--reference FILE | --reference-spp N] [--pass1-share S] [--out DIR] [--name NAME]\n"
    "         [--methods firstpass,final,guided,path] [--seed N] [--seeds K]\n"
    "Renders SCENE with every method at each wall-clock budget (seconds), compares each image with a\n"
    "path-traced reference (cached in bench/cache unless --reference is given) and writes NAME.csv,\n"
    "NAME-chart.png and NAME-sheet.png to DIR (default bench/charts). Defaults: 160x90, budgets\n"
    "1,2,4,8,16, reference 2048 spp, seed 1, one seed per point.\n";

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
    else if (arg == "--methods") {
      options.methods.clear();
      std::stringstream list(value());
      for (std::string item; std::getline(list, item, ',');) {
        if (std::find(std::begin(kMethods), std::end(kMethods), item) == std::end(kMethods))
          throw InputError("unknown method " + item + " (firstpass, final, guided, path)");
        options.methods.push_back(item);
      }
    }
    else if (!arg.empty() && arg[0] == '-') throw InputError("unknown option " + arg);
    else options.scene = arg;
  }
  if (options.scene.empty()) throw InputError(std::string("no scene given\n") + kUsage);
  if (options.pass1Share < 0 || options.pass1Share >= 1) throw InputError("--pass1-share must be in (0, 1)");
  // (0 is the unset default: each method's own share.)
  if (options.name.empty()) options.name = options.scene.stem().string();
  return options;
}

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct Measurement {
  std::string method;
  double budget = 0, wall = 0, pass1 = 0;
  int spp = 0;
  uint64_t particles = 0;
  ImageComparison error;
  int seeds = 1;
  double relativeMseStdErr = 0;  // of the mean over the seeds (0 for one seed)
};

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
  const FrameRequest frame{view.camera, view.options.width, view.options.height};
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
  // The first-pass image keeps its fixed sample count; the others draw what the time allows.
  if (method != "firstpass") request.samplesPerPixel = 0;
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

// ---- drawing ---------------------------------------------------------------------------

struct Colour {
  float r, g, b;
  std::vector<float> rgb() const { return {r, g, b}; }
};
const std::map<std::string, Colour> kMethodColours = {{"firstpass", {0.55f, 0.55f, 0.55f}},
                                                     {"final", {0.85f, 0.15f, 0.1f}},
                                                     {"guided", {0.1f, 0.55f, 0.15f}},
                                                     {"path", {0.1f, 0.3f, 0.85f}}};

bool drawText(OIIO::ImageBuf& buf, int x, int y, const std::string& text, int size, Colour colour,
              IBA::TextAlignX align = IBA::TextAlignX::Left) {
  return IBA::render_text(buf, x, y, text, size, kFont, colour.rgb(), align, IBA::TextAlignY::Baseline);
}

// A line `width` pixels thick (render_line draws one pixel).
void thickLine(OIIO::ImageBuf& buf, int x1, int y1, int x2, int y2, Colour colour, int width) {
  for (int dx = -(width / 2); dx <= width / 2; ++dx)
    for (int dy = -(width / 2); dy <= width / 2; ++dy)
      IBA::render_line(buf, x1 + dx, y1 + dy, x2 + dx, y2 + dy, colour.rgb());
}

std::string shortNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

void writePng(OIIO::ImageBuf& buf, const fs::path& path) {
  buf.set_write_format(OIIO::TypeDesc::UINT8);
  if (!buf.write(path.string())) throw SystemError("cannot write " + path.string() + ": " + buf.geterror());
}

// Relative MSE against wall time, both log scale, decade grid lines.
void drawChart(const std::vector<Measurement>& results, const std::string& title, const fs::path& path) {
  const int width = 820, height = 560, left = 90, right = 170, top = 50, bottom = 70;
  OIIO::ImageBuf chart(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT));
  IBA::fill(chart, {1.0f, 1.0f, 1.0f});
  double xMin = 1e30, xMax = 0, yMin = 1e30, yMax = 0;
  for (const Measurement& m : results) {
    if (!(m.error.relativeMse > 0) || !std::isfinite(m.error.relativeMse)) continue;
    xMin = std::min(xMin, m.wall), xMax = std::max(xMax, m.wall);
    yMin = std::min(yMin, m.error.relativeMse), yMax = std::max(yMax, m.error.relativeMse);
  }
  const double lx0 = std::floor(std::log10(xMin) * 2) / 2, lx1 = std::ceil(std::log10(xMax) * 2) / 2;
  const double ly0 = std::floor(std::log10(yMin)), ly1 = std::ceil(std::log10(yMax));
  const int plotW = width - left - right, plotH = height - top - bottom;
  auto px = [&](double x) { return left + int(std::lround((std::log10(x) - lx0) / (lx1 - lx0) * plotW)); };
  auto py = [&](double y) { return top + int(std::lround((ly1 - std::log10(y)) / std::max(ly1 - ly0, 1.0) * plotH)); };
  const Colour grid{0.85f, 0.85f, 0.85f}, ink{0.1f, 0.1f, 0.1f};
  // Grid: 1, 2, 5 per decade on the time axis, 1..9 per decade on the error axis.
  for (int exponent = int(std::floor(lx0)); exponent <= int(std::floor(lx1)); ++exponent)
    for (double step : {1.0, 2.0, 5.0}) {
      const double decade = std::pow(10.0, exponent);
      const double x = decade * step;
      if (std::log10(x) < lx0 - 1e-9 || std::log10(x) > lx1 + 1e-9) continue;
      IBA::render_line(chart, px(x), top, px(x), top + plotH, grid.rgb());
      drawText(chart, px(x), top + plotH + 20, shortNumber(x), 14, ink, IBA::TextAlignX::Center);
    }
  for (int exponent = int(ly0); exponent <= int(ly1); ++exponent) {
    const double decade = std::pow(10.0, exponent);
    for (int step = 1; step <= 9; ++step) {
      const double y = decade * step;
      if (std::log10(y) > ly1 + 1e-9) break;
      IBA::render_line(chart, left, py(y), left + plotW, py(y), step == 1 ? Colour{0.7f, 0.7f, 0.7f}.rgb() : grid.rgb());
    }
    char label[32];
    std::snprintf(label, sizeof label, "1e%d", int(std::lround(std::log10(decade))));
    drawText(chart, left - 8, py(decade) + 5, label, 14, ink, IBA::TextAlignX::Right);
  }
  IBA::render_box(chart, left, top, left + plotW, top + plotH, ink.rgb());
  drawText(chart, left + plotW / 2, height - 22, "wall-clock time [s] (pass 1 included)", 16, ink,
           IBA::TextAlignX::Center);
  drawText(chart, 12, top - 14, "relative MSE", 16, ink);
  drawText(chart, left + plotW / 2, 30, title, 18, ink, IBA::TextAlignX::Center);
  int legendY = top + 20;
  for (const char* method : kMethods) {
    const Colour colour = kMethodColours.at(method);
    std::vector<const Measurement*> curve;
    for (const Measurement& m : results)
      if (m.method == method && m.error.relativeMse > 0 && std::isfinite(m.error.relativeMse)) curve.push_back(&m);
    std::sort(curve.begin(), curve.end(), [](auto* a, auto* b) { return a->wall < b->wall; });
    for (size_t i = 1; i < curve.size(); ++i)
      thickLine(chart, px(curve[i - 1]->wall), py(curve[i - 1]->error.relativeMse), px(curve[i]->wall),
                py(curve[i]->error.relativeMse), colour, 3);
    for (const Measurement* m : curve) {
      const int x = px(m->wall), y = py(m->error.relativeMse);
      IBA::render_box(chart, x - 4, y - 4, x + 4, y + 4, colour.rgb(), true);
      const double low = m->error.relativeMse - m->relativeMseStdErr, high = m->error.relativeMse + m->relativeMseStdErr;
      if (m->relativeMseStdErr > 0 && low > 0) {  // one standard error of the mean
        thickLine(chart, x, py(low), x, py(high), colour, 1);
        thickLine(chart, x - 6, py(low), x + 6, py(low), colour, 1);
        thickLine(chart, x - 6, py(high), x + 6, py(high), colour, 1);
      }
    }
    thickLine(chart, left + plotW + 15, legendY - 5, left + plotW + 45, legendY - 5, colour, 3);
    drawText(chart, left + plotW + 52, legendY, method, 16, ink);
    legendY += 26;
  }
  writePng(chart, path);
}

// Relative error of each pixel (mean over R, G, B of |a - b| / (b + 0.01)) mapped on a log
// scale from 1e-3 (black) through blue, magenta, orange to 1 (yellow-white).
std::vector<uint8_t> errorFalseColour(const RenderedImage& image, const RenderedImage& reference) {
  const ImageLayer* a = image.findLayer("");
  const ImageLayer* b = reference.findLayer("");
  const size_t ca = a->channels.size(), cb = b->channels.size();
  const Colour ramp[] = {{0, 0, 0}, {0.1f, 0.1f, 0.8f}, {0.8f, 0.1f, 0.7f}, {1.0f, 0.55f, 0.0f}, {1, 1, 0.8f}};
  std::vector<uint8_t> out(size_t(image.width) * image.height * 3);
  for (size_t p = 0; p < size_t(image.width) * image.height; ++p) {
    double error = 0;
    for (size_t c = 0; c < 3; ++c)
      error += std::abs(a->pixels[p * ca + c] - b->pixels[p * cb + c]) / (b->pixels[p * cb + c] + 0.01);
    const double t = std::clamp((std::log10(std::max(error / 3, 1e-6)) + 3) / 3, 0.0, 1.0) * 4;
    const int i = std::min(int(t), 3);
    const double f = t - i;
    const float rgb[3] = {float(ramp[i].r + f * (ramp[i + 1].r - ramp[i].r)),
                          float(ramp[i].g + f * (ramp[i + 1].g - ramp[i].g)),
                          float(ramp[i].b + f * (ramp[i + 1].b - ramp[i].b))};
    for (int c = 0; c < 3; ++c) out[p * 3 + c] = uint8_t(std::lround(rgb[c] * 255));
  }
  return out;
}

void drawSheet(const std::vector<std::pair<std::string, std::vector<uint8_t>>>& panels, int w, int h,
               const fs::path& path) {
  const int scale = std::max(1, 320 / w), pw = w * scale, ph = h * scale, gap = 6, labelH = 28;
  OIIO::ImageBuf sheet(OIIO::ImageSpec(int(panels.size()) * (pw + gap) + gap, ph + labelH + gap, 3, OIIO::TypeDesc::UINT8));
  IBA::fill(sheet, {1.0f, 1.0f, 1.0f});
  for (size_t i = 0; i < panels.size(); ++i) {
    const int x0 = gap + int(i) * (pw + gap);
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        const uint8_t* rgb = &panels[i].second[(size_t(y / scale) * w + x / scale) * 3];
        const float value[3] = {rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f};
        sheet.setpixel(x0 + x, gap + y, value);
      }
    drawText(sheet, x0 + pw / 2, gap + ph + 20, panels[i].first, 15, {0.1f, 0.1f, 0.1f}, IBA::TextAlignX::Center);
  }
  writePng(sheet, path);
}

int run(int argc, char** argv) {
  const Options options = parseOptions(argc, argv);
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
  RenderedImage sheetFirstPass, sheetFinal;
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
      // The sheet shows the largest budget's images.
      if (budget >= sheetBudget && m.method == "firstpass") sheetFirstPass = std::move(images[i]), sheetBudget = budget;
      if (budget >= sheetBudget && m.method == "final") sheetFinal = std::move(images[i]), sheetBudget = budget;
    }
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
  // Panels of methods left out by --methods are left out of the sheet too.
  const std::string b = shortNumber(sheetBudget) + " s";
  std::vector<std::pair<std::string, std::vector<uint8_t>>> panels;
  if (sheetFirstPass.width > 0) panels.push_back({"first pass, " + b, encodeForDisplay(sheetFirstPass, {})});
  if (sheetFinal.width > 0) panels.push_back({"final, " + b, encodeForDisplay(sheetFinal, {})});
  panels.push_back({"reference", encodeForDisplay(reference, {})});
  if (sheetFinal.width > 0) panels.push_back({"|final - ref| / ref, 1e-3..1", errorFalseColour(sheetFinal, reference)});
  drawSheet(panels, options.width, options.height, options.outDir / (options.name + "-sheet.png"));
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
