// `twopass report IMAGE... -o PAGE.html`: the comparison page (report/comparison_page.h) of
// one render, or with --frames of every frame of a batch.
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "cli/render_frames.h"
#include "core/error.h"
#include "report/comparison_page.h"

namespace twopass::cli {
namespace {

std::filesystem::path expanded(const std::filesystem::path& pattern, int64_t frame) {
  return expandFramePattern(pattern.string(), frame);
}

ReportRequest requestOf(const ReportOptions& options) {
  ReportRequest request;
  request.title = options.title;
  request.display.view = options.view;
  request.display.ocioConfig = options.ocioConfig;
  const bool hasReference = !options.reference.empty();
  if (!options.frames) {
    ReportFrame frame{std::nullopt, options.images, std::nullopt};
    if (hasReference) frame.reference = options.reference;
    request.frames.push_back(std::move(frame));
    return request;
  }
  // Several frames of one pattern without a placeholder would show one file again and again.
  if (options.frames->size() > 1)
    for (const auto& pattern : options.images)
      if (!hasFramePlaceholder(pattern.string()))
        throw InputError("report: image '" + pattern.string() +
                         "' has no frame placeholder (# or {frame}) for the frames of --frames");
  const bool referencePerFrame = hasReference && hasFramePlaceholder(options.reference.string());
  for (const int64_t number : *options.frames) {
    ReportFrame frame{number, {}, std::nullopt};
    for (const auto& pattern : options.images) frame.images.push_back(expanded(pattern, number));
    // A reference without a placeholder: one still for every frame (a camera standing still).
    if (hasReference) frame.reference = referencePerFrame ? expanded(options.reference, number) : options.reference;
    request.frames.push_back(std::move(frame));
  }
  return request;
}

}  // namespace

int runReport(const ReportOptions& options) {
  writeComparisonPage(requestOf(options), options.output);
  std::error_code error;
  const auto bytes = std::filesystem::file_size(options.output, error);
  std::cerr << "twopass: wrote " << options.output.string() << " (" << (error ? 0 : (bytes + 512) / 1024)
            << " KB)\n";
  return kExitOk;
}

}  // namespace twopass::cli
