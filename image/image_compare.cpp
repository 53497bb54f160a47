#include "image/image_compare.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.h"
#include "image/beauty_rgb.h"

namespace twopass {
namespace {

// A view of a packed RGB float array as an OIIO buffer (no copy).
OIIO::ImageBuf wrapRgb(std::vector<float>& rgb, int width, int height) {
  return OIIO::ImageBuf(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT), rgb.data());
}

nlohmann::json numberOrNull(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }

}  // namespace

ImageComparison compareImages(const RenderedImage& image, const RenderedImage& reference) {
  if (image.width != reference.width || image.height != reference.height)
    throw InputError("cannot compare a " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                     " image with a " + std::to_string(reference.width) + " x " + std::to_string(reference.height) +
                     " reference");
  std::vector<float> a = extractBeautyRgb(image, "image");
  std::vector<float> b = extractBeautyRgb(reference, "reference");

  ImageComparison result;
  result.width = image.width;
  result.height = image.height;
  {
    OIIO::ImageBuf imageBuffer = wrapRgb(a, image.width, image.height);
    OIIO::ImageBuf referenceBuffer = wrapRgb(b, image.width, image.height);
    // Thresholds at the float maximum: `error` then flags only a failure to compare, not
    // pixels that differ.
    constexpr float kNeverFails = std::numeric_limits<float>::max();
    const OIIO::ImageBufAlgo::CompareResults differences =
        OIIO::ImageBufAlgo::compare(imageBuffer, referenceBuffer, kNeverFails, kNeverFails);
    if (differences.error) throw SystemError("OpenImageIO could not compare the images: " + OIIO::geterror());
    result.rmse = differences.rms_error;
  }

  // Relative error, means and the worst pixel in one pass, in double.
  const std::size_t pixelCount = std::size_t(image.width) * std::size_t(image.height);
  double relativeSum = 0, imageSum = 0, referenceSum = 0;
  double worst = -1;
  std::size_t worstPixel = 0;
  for (std::size_t pixel = 0; pixel < pixelCount; ++pixel) {
    double pixelRelative = 0;
    for (int c = 0; c < 3; ++c) {
      const double value = a[pixel * 3 + c], expected = b[pixel * 3 + c];
      pixelRelative += (value - expected) * (value - expected) / (expected * expected + kRelativeMseEpsilon);
      imageSum += value;
      referenceSum += expected;
    }
    relativeSum += pixelRelative;
    pixelRelative /= 3;
    // A NaN pixel is the worst of all (the first one found).
    const bool worse = std::isnan(pixelRelative) ? !std::isnan(worst) : pixelRelative > worst;
    if (worse) {
      worst = pixelRelative;
      worstPixel = pixel;
    }
  }
  const double sampleCount = double(pixelCount) * 3;
  result.relativeMse = relativeSum / sampleCount;
  const double imageMean = imageSum / sampleCount, referenceMean = referenceSum / sampleCount;
  result.meanRelativeBias = (imageMean - referenceMean) / referenceMean;
  result.worstX = int(worstPixel % std::size_t(image.width));
  result.worstY = int(worstPixel / std::size_t(image.width));
  result.worstValue = (double(a[worstPixel * 3]) + a[worstPixel * 3 + 1] + a[worstPixel * 3 + 2]) / 3;
  result.worstReference = (double(b[worstPixel * 3]) + b[worstPixel * 3 + 1] + b[worstPixel * 3 + 2]) / 3;
  result.worstError = worst;
  return result;
}

std::string comparisonToJson(const ImageComparison& comparison) {
  const nlohmann::json json = {
      {"width", comparison.width},
      {"height", comparison.height},
      {"rmse", numberOrNull(comparison.rmse)},
      {"relativeMse", numberOrNull(comparison.relativeMse)},
      {"relativeMseEpsilon", kRelativeMseEpsilon},
      {"meanRelativeBias", numberOrNull(comparison.meanRelativeBias)},
      {"worstX", comparison.worstX},
      {"worstY", comparison.worstY},
      {"worstValue", numberOrNull(comparison.worstValue)},
      {"worstReference", numberOrNull(comparison.worstReference)},
      {"worstError", numberOrNull(comparison.worstError)},
  };
  return json.dump(2) + "\n";
}

std::string comparisonToText(const ImageComparison& comparison) {
  char text[640];
  std::snprintf(text, sizeof text,
                "size:                %d x %d\n"
                "RMSE:                %.6g\n"
                "relative MSE:        %.6g   (epsilon %g)\n"
                "mean relative bias:  %+.4g%%\n"
                "worst pixel:         (%d, %d) value %.6g, reference %.6g, relative squared error %.6g\n",
                comparison.width, comparison.height, comparison.rmse, comparison.relativeMse, kRelativeMseEpsilon,
                comparison.meanRelativeBias * 100, comparison.worstX, comparison.worstY, comparison.worstValue,
                comparison.worstReference, comparison.worstError);
  return text;
}

}  // namespace twopass
