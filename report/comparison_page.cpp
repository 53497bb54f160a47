#include "report/comparison_page.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "image/beauty_rgb.h"
#include "image/image_compare.h"
#include "image/image_output.h"
#include "report/page_assets.h"
#include "report/page_payload.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// 37 nodes a side: OCIO's 8-bit codes to within a few code values (tests/report).
constexpr int kLutSize = 37;

// readImage would also take a PNG (or a PNG named .exr): the page needs linear data.
void requireExr(const fs::path& path) {
  std::error_code error;
  if (!fs::exists(path, error)) throw InputError("image '" + path.string() + "' does not exist");
  if (fs::is_directory(path, error)) throw InputError("image '" + path.string() + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {};
  in.read(reinterpret_cast<char*>(magic), 4);
  const bool exr = in && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
  if (!exr) throw InputError("image '" + path.string() + "' is not an OpenEXR file (the page needs linear data)");
}

std::string lookup(const RenderedImage& image, const std::string& key) {
  for (const auto& [name, value] : image.metadata)
    if (name == key) return value;
  return "";
}

// What a reader calls the image: its method, else its file name.
std::string labelOf(const RenderedImage& image, const fs::path& file) {
  const std::string method = lookup(image, "method");
  if (method == "firstpass") return "first pass";
  return method.empty() ? file.stem().string() : method;
}

json numberOrNull(double value) { return std::isfinite(value) ? json(value) : json(); }

struct LoadedImage {
  RenderedImage image;
  std::vector<float> rgb;
};

// The one size of every image of a page, and the file that set it (for messages).
struct PageSize {
  int width = 0, height = 0;
  fs::path file;
};

LoadedImage load(const fs::path& file, PageSize& size) {
  requireExr(file);
  LoadedImage loaded{readImage(file), {}};
  loaded.rgb = extractBeautyRgb(loaded.image, "image '" + file.string() + "'");
  if (size.file.empty()) {
    size = {loaded.image.width, loaded.image.height, file};
  } else if (loaded.image.width != size.width || loaded.image.height != size.height) {
    throw InputError("image '" + file.string() + "' is " + std::to_string(loaded.image.width) + " x " +
                     std::to_string(loaded.image.height) + ", but '" + size.file.string() + "' is " +
                     std::to_string(size.width) + " x " + std::to_string(size.height) +
                     " (a page compares images of one size)");
  }
  return loaded;
}

json imageEntry(const LoadedImage& loaded, const fs::path& file, const std::string& label, const std::string& role) {
  json metadata = json::object();
  for (const auto& [key, value] : loaded.image.metadata) metadata[key] = value;
  return {{"label", label}, {"role", role}, {"file", file.string()}, {"metadata", metadata},
          {"pixels", base64(gzipBytes(halfPlanes(loaded.rgb)))}};
}

// "kitchen.gltf, camera Camera": what the first image shows, else its file name.
std::string defaultTitle(const fs::path& firstFile) {
  const RenderedImage header{0, 0, {}, readImageMetadata(firstFile)};
  const std::string scene = lookup(header, "scene"), camera = lookup(header, "camera");
  if (scene.empty()) return firstFile.filename().string();
  return fs::path(scene).filename().string() + (camera.empty() ? "" : ", camera " + camera);
}

json frameEntry(const ReportFrame& frame, PageSize& size) {
  std::optional<LoadedImage> reference;
  if (frame.reference) reference = load(*frame.reference, size);
  json images = json::array();
  std::vector<std::string> labels;
  for (const fs::path& file : frame.images) {
    const LoadedImage loaded = load(file, size);
    std::string label = labelOf(loaded.image, file);
    if (std::ranges::count(labels, label) > 0) label += " (" + file.filename().string() + ")";
    labels.push_back(label);
    json entry = imageEntry(loaded, file, label, "image");
    if (reference) {
      const ImageComparison comparison = compareImages(loaded.image, reference->image);
      entry["stats"] = {{"relativeMse", numberOrNull(comparison.relativeMse)},
                        {"meanRelativeBias", numberOrNull(comparison.meanRelativeBias)},
                        {"rmse", numberOrNull(comparison.rmse)}};
    }
    images.push_back(std::move(entry));
  }
  if (reference) images.push_back(imageEntry(*reference, *frame.reference, "reference", "reference"));
  return {{"number", frame.number ? json(*frame.number) : json()}, {"images", images}};
}

// JSON inside <script>: no '<' at all, so neither "</script>" nor "<!--" can occur. JSON has
// '<' only inside strings, where \u003c means the same.
std::string scriptSafeJson(const json& data) {
  const std::string text = data.dump();
  std::string safe;
  safe.reserve(text.size());
  for (const char c : text) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);
  return safe;
}

std::string htmlEscaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

// The template's next `marker` from `from` on, replaced by `content`; returns where the content
// ends, so that a marker's text inside earlier content (a title) is never taken for one.
std::size_t fill(std::string& page, const std::string& marker, const std::string& content, std::size_t from) {
  const std::size_t at = page.find(marker, from);
  if (at == std::string::npos) throw std::logic_error("report page template lacks " + marker);
  page.replace(at, marker.size(), content);
  return at + content.size();
}

std::string lowercaseExtension(const fs::path& path) {
  std::string extension = path.extension().string();
  std::ranges::transform(extension, extension.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return extension;
}

void validatePageOutput(const fs::path& output) {
  const std::string extension = lowercaseExtension(output);
  if (extension != ".html" && extension != ".htm")
    throw InputError("output '" + output.string() + "': a report page ends in .html");
  const fs::path folder = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  std::error_code error;
  if (fs::is_directory(output, error)) throw InputError("output '" + output.string() + "' is a directory");
  if (!fs::is_directory(folder, error))
    throw InputError("output '" + output.string() + "': folder '" + folder.string() + "' does not exist");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw InputError("output '" + output.string() + "': folder '" + folder.string() + "' is not writable");
}

}  // namespace

std::string buildComparisonPage(const ReportRequest& request) {
  if (request.frames.empty()) throw InputError("report: no frames to show");
  const DisplayLut lut = bakeDisplayLut(request.display, kLutSize);
  const std::vector<std::string> views = availableViews(request.display);
  const std::string view = request.display.view.empty() ? views.front() : request.display.view;

  PageSize size;
  json frames = json::array();
  for (const ReportFrame& frame : request.frames) {
    if (frame.images.empty() && !frame.reference) throw InputError("report: a frame without images");
    frames.push_back(frameEntry(frame, size));
  }
  const fs::path& firstImage = request.frames.front().images.empty() ? *request.frames.front().reference
                                                                      : request.frames.front().images.front();
  const json data = {{"title", request.title.empty() ? defaultTitle(firstImage) : request.title},
                     {"width", size.width},
                     {"height", size.height},
                     {"view", view},
                     {"relativeMseEpsilon", kRelativeMseEpsilon},
                     {"lut", {{"size", lut.size}, {"offset", kLutOffset}, {"stops", kLutStops},
                              {"codes", base64(gzipBytes(lut.codes))}}},
                     {"frames", frames}};

  std::string page = kReportPageHtml;
  std::size_t at = fill(page, "{{TITLE}}", htmlEscaped(data["title"].get<std::string>()), 0);
  at = fill(page, "/*{{STYLE}}*/", kReportPageCss, at);
  at = fill(page, "{{DATA}}", scriptSafeJson(data), at);
  fill(page, "/*{{SCRIPT}}*/", kReportPageScript, at);
  return page;
}

void writeComparisonPage(const ReportRequest& request, const fs::path& output) {
  validatePageOutput(output);
  const std::string page = buildComparisonPage(request);
  writeFileAtomically(output, std::vector<unsigned char>(page.begin(), page.end()));
}

}  // namespace twopass
