#include "image/beauty_rgb.h"

#include <algorithm>
#include <cstddef>

#include "core/error.h"

namespace twopass {

std::vector<float> extractBeautyRgb(const RenderedImage& image, const std::string& imageName) {
  const ImageLayer* beauty = image.findLayer("");
  if (!beauty) throw InputError(imageName + ": no beauty layer (channels R, G, B)");
  const std::vector<std::string>& channels = beauty->channels;
  auto indexOf = [&](const char* name) -> std::ptrdiff_t {
    auto found = std::find(channels.begin(), channels.end(), name);
    if (found == channels.end()) throw InputError(imageName + ": beauty layer has no channel " + name);
    return found - channels.begin();
  };
  const std::ptrdiff_t r = indexOf("R"), g = indexOf("G"), b = indexOf("B");
  if (image.width <= 0 || image.height <= 0)
    throw InputError(imageName + ": empty image (" + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + ")");
  const std::size_t pixelCount = std::size_t(image.width) * std::size_t(image.height);
  const std::size_t stride = channels.size();
  if (beauty->pixels.size() != pixelCount * stride)
    throw InputError(imageName + ": beauty layer holds " + std::to_string(beauty->pixels.size()) +
                     " values, expected " + std::to_string(pixelCount * stride));
  std::vector<float> rgb(pixelCount * 3);
  for (std::size_t pixel = 0; pixel < pixelCount; ++pixel) {
    const float* source = beauty->pixels.data() + pixel * stride;
    rgb[pixel * 3 + 0] = source[r];
    rgb[pixel * 3 + 1] = source[g];
    rgb[pixel * 3 + 2] = source[b];
  }
  return rgb;
}

}  // namespace twopass
