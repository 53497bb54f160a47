#include "scene/texture_lookup.h"

#include <cmath>

namespace twopass {

int wrapTexelIndex(int index, int size, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::ClampToEdge:
      return std::clamp(index, 0, size - 1);
    case TextureWrap::MirroredRepeat: {
      const int period = 2 * size;
      int m = index % period;
      if (m < 0) m += period;
      return m < size ? m : period - 1 - m;
    }
    case TextureWrap::Repeat:
    default: {
      int m = index % size;
      return m < 0 ? m + size : m;
    }
  }
}

namespace {

Rgb texel(const Texture& texture, int x, int y) {
  const size_t i = 3 * (size_t(y) * size_t(texture.width) + size_t(x));
  return {texture.rgb[i], texture.rgb[i + 1], texture.rgb[i + 2]};
}

// Float texel coordinate to int without overflow for huge or non-finite UVs.
int floorToInt(float v) {
  if (!std::isfinite(v)) return 0;
  return int(std::floor(std::clamp(v, -1.0e9f, 1.0e9f)));
}

}  // namespace

Rgb lookupTexture(const Texture& texture, Vec2 uv) {
  const int w = texture.width, h = texture.height;
  if (w <= 0 || h <= 0 || texture.rgb.size() < size_t(w) * size_t(h) * 3) return Rgb(1.0f);
  const float x = uv.x * float(w);
  const float y = uv.y * float(h);
  if (texture.nearest)
    return texel(texture, wrapTexelIndex(floorToInt(x), w, texture.wrapS), wrapTexelIndex(floorToInt(y), h, texture.wrapT));
  // Bilinear between the four texel centres around (x, y).
  const float fx = x - 0.5f, fy = y - 0.5f;
  const int x0 = floorToInt(fx), y0 = floorToInt(fy);
  const float tx = std::isfinite(fx) ? fx - std::floor(fx) : 0.0f;
  const float ty = std::isfinite(fy) ? fy - std::floor(fy) : 0.0f;
  const int xa = wrapTexelIndex(x0, w, texture.wrapS), xb = wrapTexelIndex(x0 + 1, w, texture.wrapS);
  const int ya = wrapTexelIndex(y0, h, texture.wrapT), yb = wrapTexelIndex(y0 + 1, h, texture.wrapT);
  const Rgb top = texel(texture, xa, ya) * (1 - tx) + texel(texture, xb, ya) * tx;
  const Rgb bottom = texel(texture, xa, yb) * (1 - tx) + texel(texture, xb, yb) * tx;
  return top * (1 - ty) + bottom * ty;
}

}  // namespace twopass
