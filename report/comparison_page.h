// `twopass report`: one self-contained HTML page comparing renders of one view (first pass,
// final, a reference, ...) or of every frame of a batch. The page holds the linear images
// (half floats, gzip, base64) and the OCIO view as a 3D LUT, so that its exposure control
// acts on the HDR data; its script draws the images, a split slider between any two, a
// false-colour error against the reference and, for a batch, a strip of frames.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "image/display_transform.h"

namespace twopass {

struct ReportFrame {
  std::optional<int64_t> number;                   // the animation frame; none for a still
  std::vector<std::filesystem::path> images;       // EXR files, shown in this order
  std::optional<std::filesystem::path> reference;  // EXR: the error and the numbers are against it
};

struct ReportRequest {
  std::string title;                // empty: the scene and camera of the first image
  std::vector<ReportFrame> frames;  // at least one; each with the same number of images
  DisplaySettings display;          // the view (and config) the page's LUT bakes; exposure ignored
};

// Reads every image (EXR only: checked by the file's magic number), compares each with its
// frame's reference (compareImages: relative MSE, bias, RMSE) and returns the page. InputError
// naming the file for a missing, unreadable or non-EXR file, an image without beauty RGB, or
// images (across frames too) of different sizes.
std::string buildComparisonPage(const ReportRequest& request);

// buildComparisonPage, then an atomic write (image/image_output.h): on any error nothing is
// written. InputError for an output that is not .html or whose folder does not exist.
void writeComparisonPage(const ReportRequest& request, const std::filesystem::path& output);

}  // namespace twopass
