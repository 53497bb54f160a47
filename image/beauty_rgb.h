// Shared by the PNG writer and the comparison: the beauty layer's R, G, B as a packed array.
#pragma once

#include <string>
#include <vector>

#include "image/rendered_image.h"

namespace twopass {

// Interleaved RGB (width * height * 3 floats) from layer "" channels R, G, B in any order
// and alongside any others (A). InputError naming `imageName` when there is no beauty RGB
// or the layer's pixel count does not match width * height.
std::vector<float> extractBeautyRgb(const RenderedImage& image, const std::string& imageName);

}  // namespace twopass
