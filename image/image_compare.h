// Error of an image against a reference (METHOD.md section 4): the numbers the
// speed-against-accuracy chart and `twopass compare` report.
#pragma once

#include <string>

#include "image/rendered_image.h"

namespace twopass {

// Added to b^2 in the relative MSE so that black reference pixels do not dominate: 1e-2 is
// the usual choice in rendering papers (Rousselle et al.'s adaptive-rendering papers and the
// denoising work after them).
inline constexpr double kRelativeMseEpsilon = 1e-2;

// All over the beauty R, G, B (a = image, b = reference, each pixel and channel):
//   rmse             = sqrt(mean (a - b)^2)
//   relativeMse      = mean (a - b)^2 / (b^2 + kRelativeMseEpsilon)
//   meanRelativeBias = (mean a - mean b) / mean b   (inf or nan when mean b = 0)
// The worst pixel is the one with the largest relative squared error averaged over its three
// channels (the first in row order on ties); worstValue and worstReference are the means of
// its R, G, B in the image and the reference, worstError its averaged relative squared error.
// Non-finite pixels make the metrics non-finite (a renderer producing NaN is a bug to show).
struct ImageComparison {
  double rmse = 0, relativeMse = 0, meanRelativeBias = 0;
  int worstX = 0, worstY = 0;
  double worstValue = 0, worstReference = 0;
  double worstError = 0;
  int width = 0, height = 0;
};

// InputError when the sizes differ or either image lacks beauty R, G, B.
ImageComparison compareImages(const RenderedImage& image, const RenderedImage& reference);

// One JSON object with the fields above (same names) plus "relativeMseEpsilon"; non-finite
// numbers become null.
std::string comparisonToJson(const ImageComparison& comparison);

// A few aligned human-readable lines.
std::string comparisonToText(const ImageComparison& comparison);

}  // namespace twopass
