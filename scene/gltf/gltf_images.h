// Decoding base-colour images with OpenImageIO from the encoded bytes tinygltf kept.
#pragma once

#include <tiny_gltf.h>

#include "scene/gltf/gltf_common.h"
#include "scene/scene_description.h"

namespace twopass::gltf_detail {

// tinygltf image-loader callback: keeps the encoded bytes, decodes nothing (so only images a
// baseColorTexture uses are ever decoded, and by OpenImageIO rather than stb).
bool keepEncodedImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int reqWidth,
                      int reqHeight, const unsigned char* bytes, int size, void* userData);

// Decodes /images/<index> to linear RGB (sRGB transfer removed), row 0 at the top.
// A missing or undecodable image is an InputError naming /images/<index>.
Texture decodeSrgbImage(const LoadContext& ctx, const tinygltf::Image& image, size_t index);

// The sRGB electro-optical transfer function, value in [0,1].
float srgbToLinear(float c);

}  // namespace twopass::gltf_detail
