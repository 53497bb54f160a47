// Drawing for bench/speed_accuracy: the chart (relative MSE against wall time, log-log, one
// curve per method) and the comparison sheet (panels side by side, with a false-colour error
// panel), with OpenImageIO.
#pragma once

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "image/image_compare.h"
#include "image/rendered_image.h"

namespace twopass::bench {

namespace fs = std::filesystem;
namespace IBA = OIIO::ImageBufAlgo;

inline const char* const kMethods[] = {"firstpass", "final", "guided", "path", "radiosity", "photonmap"};
inline const std::string kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct Measurement {
  std::string method;
  double budget = 0, wall = 0, pass1 = 0;
  int spp = 0;
  uint64_t particles = 0;
  ImageComparison error;
  int seeds = 1;
  double relativeMseStdErr = 0;  // of the mean over the seeds (0 for one seed)
};

// ---- drawing ---------------------------------------------------------------------------

struct Colour {
  float r, g, b;
  std::vector<float> rgb() const { return {r, g, b}; }
};
inline const std::map<std::string, Colour> kMethodColours = {{"firstpass", {0.55f, 0.55f, 0.55f}},
                                                     {"final", {0.85f, 0.15f, 0.1f}},
                                                     {"guided", {0.1f, 0.55f, 0.15f}},
                                                     {"path", {0.1f, 0.3f, 0.85f}},
                                                     {"radiosity", {0.85f, 0.55f, 0.05f}},
                                                     {"photonmap", {0.55f, 0.2f, 0.75f}}};

inline bool drawText(OIIO::ImageBuf& buf, int x, int y, const std::string& text, int size, Colour colour,
              IBA::TextAlignX align = IBA::TextAlignX::Left) {
  return IBA::render_text(buf, x, y, text, size, kFont, colour.rgb(), align, IBA::TextAlignY::Baseline);
}

// A line `width` pixels thick (render_line draws one pixel).
inline void thickLine(OIIO::ImageBuf& buf, int x1, int y1, int x2, int y2, Colour colour, int width) {
  for (int dx = -(width / 2); dx <= width / 2; ++dx)
    for (int dy = -(width / 2); dy <= width / 2; ++dy)
      IBA::render_line(buf, x1 + dx, y1 + dy, x2 + dx, y2 + dy, colour.rgb());
}

inline std::string shortNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

inline void writePng(OIIO::ImageBuf& buf, const fs::path& path) {
  buf.set_write_format(OIIO::TypeDesc::UINT8);
  if (!buf.write(path.string())) throw SystemError("cannot write " + path.string() + ": " + buf.geterror());
}

// Relative MSE against wall time, both log scale, decade grid lines.
inline void drawChart(const std::vector<Measurement>& results, const std::string& title, const fs::path& path) {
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
    if (curve.empty()) continue;  // a method not measured has no line in the legend either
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
inline std::vector<uint8_t> errorFalseColour(const RenderedImage& image, const RenderedImage& reference) {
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

// One sheet panel: a label and w x h sRGB pixels; an empty panel leaves its place blank.
using SheetPanel = std::pair<std::string, std::vector<uint8_t>>;

// Rows of panels, each row left-aligned (a comparison sheet: images above, their errors below).
inline void drawSheet(const std::vector<std::vector<SheetPanel>>& rows, int w, int h, const fs::path& path) {
  const int scale = std::max(1, 320 / w), pw = w * scale, ph = h * scale, gap = 6, labelH = 28;
  size_t columns = 0;
  for (const auto& row : rows) columns = std::max(columns, row.size());
  const int rowH = ph + labelH + gap;
  OIIO::ImageBuf sheet(OIIO::ImageSpec(int(columns) * (pw + gap) + gap, int(rows.size()) * rowH + gap, 3,
                                       OIIO::TypeDesc::UINT8));
  IBA::fill(sheet, {1.0f, 1.0f, 1.0f});
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t i = 0; i < rows[r].size(); ++i) {
      const SheetPanel& panel = rows[r][i];
      if (panel.second.empty()) continue;
      const int x0 = gap + int(i) * (pw + gap), y0 = gap + int(r) * rowH;
      for (int y = 0; y < ph; ++y)
        for (int x = 0; x < pw; ++x) {
          const uint8_t* rgb = &panel.second[(size_t(y / scale) * w + x / scale) * 3];
          const float value[3] = {rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f};
          sheet.setpixel(x0 + x, y0 + y, value);
        }
      drawText(sheet, x0 + pw / 2, y0 + ph + 20, panel.first, 15, {0.1f, 0.1f, 0.1f}, IBA::TextAlignX::Center);
    }
  writePng(sheet, path);
}

}  // namespace twopass::bench
