// Texture filtering with glTF's conventions: UV (0,0) is the top-left corner of the image
// (row 0), texel centres at ((i + 0.5) / width, (j + 0.5) / height), wrap modes per axis.
#pragma once

#include "core/math.h"
#include "scene/scene_description.h"

namespace twopass {

// Maps an integer texel coordinate into [0, size) by the wrap mode.
int wrapTexelIndex(int index, int size, TextureWrap wrap);

// Linear RGB at uv: nearest texel when texture.nearest, bilinear otherwise. A texture with
// no texels reads as white (1, 1, 1) so a missing image never darkens the base colour.
Rgb lookupTexture(const Texture& texture, Vec2 uv);

}  // namespace twopass
