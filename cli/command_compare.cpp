// `twopass compare IMAGE REFERENCE [--json]`: error metrics of an image against a reference.
#include <iostream>

#include "cli/commands.h"
#include "core/error.h"
#include "image/image_compare.h"
#include "image/image_output.h"

namespace twopass::cli {

int runCompare(const CompareOptions& options) {
  const RenderedImage image = readImage(options.image);
  const RenderedImage reference = readImage(options.reference);
  const ImageComparison comparison = compareImages(image, reference);
  std::cout << (options.json ? comparisonToJson(comparison) : comparisonToText(comparison)) << "\n";
  return kExitOk;
}

}  // namespace twopass::cli
