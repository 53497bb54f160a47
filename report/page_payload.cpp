#include "report/page_payload.h"

#include <Imath/half.h>
#include <OpenImageIO/strutil.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace twopass {

DisplayLut bakeDisplayLut(const DisplaySettings& display, int size) {
  // The nodes as the pixels of one image row, through the same view as a PNG output.
  RenderedImage nodes;
  nodes.width = size * size * size;
  nodes.height = 1;
  ImageLayer beauty{"", {"R", "G", "B"}, {}};
  beauty.pixels.reserve(std::size_t(nodes.width) * 3);
  std::vector<float> axis(size);
  for (int i = 0; i < size; ++i) axis[i] = float(kLutOffset * (std::exp2(i * kLutStops / (size - 1)) - 1));
  for (int b = 0; b < size; ++b)
    for (int g = 0; g < size; ++g)
      for (int r = 0; r < size; ++r) beauty.pixels.insert(beauty.pixels.end(), {axis[r], axis[g], axis[b]});
  nodes.layers.push_back(std::move(beauty));
  DisplaySettings baked = display;
  baked.exposureStops = 0;  // the page applies its own exposure before the LUT
  return {size, encodeForDisplay(nodes, baked)};
}

double lutCoordinate(double linear, int size) {
  if (!(linear > 0)) return 0;  // negative, zero and NaN show as black
  return std::min(double(size - 1), std::log2(linear / kLutOffset + 1) * (size - 1) / kLutStops);
}

void applyDisplayLut(const DisplayLut& lut, const float rgb[3], double codes[3]) {
  int base[3];
  double fraction[3];
  for (int c = 0; c < 3; ++c) {
    const double coordinate = lutCoordinate(rgb[c], lut.size);
    base[c] = std::min(int(coordinate), lut.size - 2);
    fraction[c] = coordinate - base[c];
  }
  for (int c = 0; c < 3; ++c) codes[c] = 0;
  for (int corner = 0; corner < 8; ++corner) {
    double weight = 1;
    std::size_t node = 0, stride = 1;
    for (int axis = 0; axis < 3; ++axis) {
      const int step = (corner >> axis) & 1;
      weight *= step ? fraction[axis] : 1 - fraction[axis];
      node += std::size_t(base[axis] + step) * stride;
      stride *= std::size_t(lut.size);
    }
    for (int c = 0; c < 3; ++c) codes[c] += weight * lut.codes[node * 3 + c];
  }
}

std::vector<std::uint8_t> halfPlanes(const std::vector<float>& rgb) {
  const std::size_t count = rgb.size(), pixels = count / 3;
  std::vector<std::uint8_t> bytes(count * 2);
  for (std::size_t pixel = 0; pixel < pixels; ++pixel)
    for (std::size_t c = 0; c < 3; ++c) {
      const std::uint16_t bits = Imath::half(rgb[pixel * 3 + c]).bits();
      const std::size_t at = c * pixels + pixel;
      bytes[at] = std::uint8_t(bits >> 8);
      bytes[count + at] = std::uint8_t(bits & 0xff);
    }
  return bytes;
}

std::vector<std::uint8_t> gzipBytes(const std::vector<std::uint8_t>& bytes) {
  z_stream stream{};
  constexpr int kGzipWindow = 15 + 16;  // zlib's way of asking for a gzip header
  if (deflateInit2(&stream, 9, Z_DEFLATED, kGzipWindow, 9, Z_DEFAULT_STRATEGY) != Z_OK)
    throw SystemError("zlib: cannot start compressing");
  std::vector<std::uint8_t> out(deflateBound(&stream, uLong(bytes.size())) + 32);
  stream.next_in = const_cast<Bytef*>(bytes.data());
  stream.avail_in = uInt(bytes.size());
  stream.next_out = out.data();
  stream.avail_out = uInt(out.size());
  const int status = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  if (status != Z_STREAM_END) throw SystemError("zlib: compression did not finish");
  return out;
}

std::vector<std::uint8_t> gunzipBytes(const std::vector<std::uint8_t>& bytes) {
  z_stream stream{};
  if (inflateInit2(&stream, 15 + 16) != Z_OK) throw SystemError("zlib: cannot start decompressing");
  stream.next_in = const_cast<Bytef*>(bytes.data());
  stream.avail_in = uInt(bytes.size());
  std::vector<std::uint8_t> out;
  int status = Z_OK;
  while (status == Z_OK) {
    std::uint8_t chunk[65536];
    stream.next_out = chunk;
    stream.avail_out = sizeof chunk;
    status = inflate(&stream, Z_NO_FLUSH);
    out.insert(out.end(), chunk, chunk + (sizeof chunk - stream.avail_out));
  }
  inflateEnd(&stream);
  if (status != Z_STREAM_END) throw InputError("not a complete gzip stream");
  return out;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  return OIIO::Strutil::base64_encode(
      OIIO::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace twopass
