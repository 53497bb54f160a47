#include "scene/gltf/gltf_images.h"

#include <array>
#include <cmath>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "scene/gltf/gltf_files.h"

namespace twopass::gltf_detail {
namespace {

// 8192 x 8192 texels: a decompression bomb (a tiny PNG claiming huge dimensions) must not
// make us allocate gigabytes; real scenes stay far below.
constexpr uint64_t kMaxTexels = uint64_t(8192) * 8192;

// OpenImageIO picks its reader by the file name's extension; choose it from the bytes.
const char* formatExtension(const std::vector<unsigned char>& b, const std::string& mimeType) {
  auto starts = [&](std::initializer_list<unsigned char> magic) {
    if (b.size() < magic.size()) return false;
    size_t i = 0;
    for (unsigned char m : magic)
      if (b[i++] != m) return false;
    return true;
  };
  if (starts({0x89, 'P', 'N', 'G'})) return ".png";
  if (starts({0xFF, 0xD8, 0xFF})) return ".jpg";
  if (starts({'B', 'M'})) return ".bmp";
  if (starts({'G', 'I', 'F'})) return ".gif";
  if (starts({'R', 'I', 'F', 'F'})) return ".webp";
  if (mimeType == "image/png") return ".png";
  if (mimeType == "image/jpeg") return ".jpg";
  return ".png";
}

std::string missingImageReason(const LoadContext& ctx, const tinygltf::Image& image) {
  if (image.bufferView >= 0) return "its bufferView holds no data";
  if (image.uri.empty()) return "no image data";
  if (isDataUri(image.uri)) return "unsupported data: URI (media type or encoding)";
  const ResolvedFile file = resolveFileUri(ctx, image.uri);
  if (!file.problem.empty()) return "uri '" + image.uri + "': " + file.problem;
  return "uri '" + image.uri + "' could not be read";
}

}  // namespace

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

bool keepEncodedImage(tinygltf::Image* image, int, std::string* err, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  if (size < 0 || (size > 0 && bytes == nullptr)) {
    if (err) *err += "invalid image data\n";
    return false;
  }
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

Texture decodeSrgbImage(const LoadContext& ctx, const tinygltf::Image& image, size_t index) {
  const std::string path = jsonPath("images", index);
  if (image.image.empty()) ctx.fail(path, "image missing: " + missingImageReason(ctx, image));

  OIIO::Filesystem::IOMemReader reader(image.image.data(), image.image.size());
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // keep colour as stored, alpha is ignored
  // OIIO 2.4 reads from memory through this attribute (the open() proxy argument is ignored).
  OIIO::Filesystem::IOProxy* proxy = &reader;
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  auto in = OIIO::ImageInput::open(std::string("memory") + formatExtension(image.image, image.mimeType), &config);
  if (!in) ctx.fail(path, "cannot decode image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1)
    ctx.fail(path, "cannot decode image: invalid dimensions");
  if (uint64_t(spec.width) * uint64_t(spec.height) > kMaxTexels)
    ctx.fail(path, "image of " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                       " texels exceeds the limit of 8192 x 8192");

  Texture tex;
  tex.name = !image.name.empty() ? image.name : !image.uri.empty() && !isDataUri(image.uri) ? image.uri : path;
  tex.width = spec.width;
  tex.height = spec.height;
  tex.rgb.resize(size_t(spec.width) * size_t(spec.height) * 3);
  const int channels = std::min(spec.nchannels, 4);
  const bool eightBit = spec.format == OIIO::TypeDesc::UINT8;
  std::array<float, 256> lut{};
  for (int i = 0; i < 256; ++i) lut[size_t(i)] = srgbToLinear(float(i) / 255.0f);

  // A band of rows at a time keeps the temporary small next to the float texture.
  const int bandRows = 64;
  std::vector<unsigned char> band8;
  std::vector<float> bandF;
  const size_t rowValues = size_t(spec.width) * size_t(channels);
  for (int y0 = 0; y0 < spec.height; y0 += bandRows) {
    const int y1 = std::min(spec.height, y0 + bandRows);
    const size_t values = rowValues * size_t(y1 - y0);
    bool ok;
    if (eightBit) {
      band8.resize(values);
      ok = in->read_scanlines(0, 0, y0 + spec.y, y1 + spec.y, 0, 0, channels, OIIO::TypeDesc::UINT8, band8.data());
    } else {
      bandF.resize(values);
      ok = in->read_scanlines(0, 0, y0 + spec.y, y1 + spec.y, 0, 0, channels, OIIO::TypeDesc::FLOAT, bandF.data());
    }
    if (!ok) ctx.fail(path, "cannot decode image: " + in->geterror());
    for (size_t i = 0; i < size_t(y1 - y0) * size_t(spec.width); ++i) {
      float* out = &tex.rgb[(size_t(y0) * size_t(spec.width) + i) * 3];
      for (int c = 0; c < 3; ++c) {
        const size_t src = i * size_t(channels) + size_t(channels >= 3 ? c : 0);  // grey replicated
        out[c] = eightBit ? lut[band8[src]] : srgbToLinear(std::clamp(bandF[src], 0.0f, 1.0f));
      }
    }
  }
  in->close();
  return tex;
}

}  // namespace twopass::gltf_detail
