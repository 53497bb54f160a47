// The binary parts of the comparison page as text: linear RGB as half floats with their
// bytes split into planes (gzip compresses the mostly constant high bytes well), gzip, base64.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "image/display_transform.h"
#include "image/rendered_image.h"

namespace twopass {

// The page's view transform as a LUT over linear RGB: node i of each axis sits at the linear
// value kLutOffset * (2^(i * kLutStops / (size - 1)) - 1), so 0 is a node and the nodes are
// spaced evenly in stops up to 2^8; at size 37 they are half a stop apart and 1.0 (where the
// Standard view clips) is node 20. Codes are 8-bit display values, R fastest then G then B,
// 3 per node, computed by encodeForDisplay (the PNG writer's own path).
inline constexpr double kLutOffset = 1.0 / 1023;
inline constexpr double kLutStops = 18;
struct DisplayLut {
  int size = 0;
  std::vector<std::uint8_t> codes;
};
DisplayLut bakeDisplayLut(const DisplaySettings& display, int size);

// Linear value -> LUT axis coordinate in [0, size - 1] (what the page's script computes).
double lutCoordinate(double linear, int size);

// Trilinear lookup, as the page's script does it: display codes (0..255, unrounded) of one
// linear colour.
void applyDisplayLut(const DisplayLut& lut, const float rgb[3], double codes[3]);

// Interleaved RGB floats -> planar R, G, B half floats, all high bytes then all low bytes.
std::vector<std::uint8_t> halfPlanes(const std::vector<float>& rgb);

std::vector<std::uint8_t> gzipBytes(const std::vector<std::uint8_t>& bytes);
std::vector<std::uint8_t> gunzipBytes(const std::vector<std::uint8_t>& bytes);  // for tests
std::string base64(const std::vector<std::uint8_t>& bytes);

}  // namespace twopass
