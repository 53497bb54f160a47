// The binary parts of the comparison page: what the page's script decodes must be what the
// C++ encoded, and the baked view must be OCIO's view.
#include <gtest/gtest.h>

#include <Imath/half.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>

#include "report/page_payload.h"

namespace twopass {
namespace {

std::vector<std::uint8_t> bytesOf(const std::string& text) { return {text.begin(), text.end()}; }

TEST(PagePayload, Base64OfRfc4648Vectors) {
  EXPECT_EQ(base64(bytesOf("")), "");
  EXPECT_EQ(base64(bytesOf("f")), "Zg==");
  EXPECT_EQ(base64(bytesOf("fo")), "Zm8=");
  EXPECT_EQ(base64(bytesOf("foo")), "Zm9v");
  EXPECT_EQ(base64(bytesOf("foob")), "Zm9vYg==");
  EXPECT_EQ(base64(bytesOf("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64(bytesOf("foobar")), "Zm9vYmFy");
  EXPECT_EQ(base64({0xff, 0xfe, 0xfd}), "//79");
}

TEST(PagePayload, GzipRoundTripsAndHasAGzipHeader) {
  std::vector<std::uint8_t> bytes(100000);
  for (std::size_t k = 0; k < bytes.size(); ++k) bytes[k] = std::uint8_t((k * 7919) % 251);
  const std::vector<std::uint8_t> packed = gzipBytes(bytes);
  ASSERT_GE(packed.size(), 18u);
  EXPECT_EQ(packed[0], 0x1f);  // what DecompressionStream('gzip') expects
  EXPECT_EQ(packed[1], 0x8b);
  EXPECT_EQ(gunzipBytes(packed), bytes);
}

TEST(PagePayload, HalfPlanesAreRedGreenBluePlanesHighBytesFirst) {
  // Two pixels: (1, 2, 0.5) and (0, -1, 65504).
  const std::vector<float> rgb = {1, 2, 0.5f, 0, -1, 65504};
  const std::vector<std::uint8_t> planes = halfPlanes(rgb);
  ASSERT_EQ(planes.size(), 12u);
  const std::uint16_t expected[6] = {0x3c00, 0x0000, 0x4000, 0xbc00, 0x3800, 0x7bff};  // R0 R1 G0 G1 B0 B1
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(planes[k], expected[k] >> 8) << k;
    EXPECT_EQ(planes[6 + k], expected[k] & 0xff) << k;
  }
}

TEST(PagePayload, LutNodesAreEvenInStopsWithZeroFirst) {
  EXPECT_EQ(lutCoordinate(0, 33), 0);
  EXPECT_EQ(lutCoordinate(-1, 33), 0);
  EXPECT_EQ(lutCoordinate(std::nan(""), 33), 0);
  EXPECT_EQ(lutCoordinate(1e30, 33), 32);
  EXPECT_NEAR(lutCoordinate(kLutOffset * (std::exp2(kLutStops) - 1), 33), 32, 1e-9);
  EXPECT_NEAR(lutCoordinate(kLutOffset * (std::exp2(kLutStops / 2) - 1), 33), 16, 1e-9);
}

// The page shows a colour through the LUT; a PNG output shows it through OCIO itself. Over
// colours spread in stops from black to far above white they agree within a few code values.
// `saturationStops`: how far below the brightest channel the others may lie.
void expectLutMatchesOcio(const std::string& view, float saturationStops, double worstAllowed, double meanAllowed) {
  DisplaySettings display;
  display.view = view;
  const DisplayLut lut = bakeDisplayLut(display, 37);
  ASSERT_EQ(lut.codes.size(), 37u * 37u * 37u * 3u);
  std::mt19937 random(7);
  std::uniform_real_distribution<float> stops(-12, 7), below(-saturationStops, 0);
  RenderedImage colours;
  colours.width = 4000;
  colours.height = 1;
  colours.layers.push_back({"", {"R", "G", "B"}, {}});
  for (int pixel = 0; pixel < colours.width; ++pixel) {
    const float level = stops(random);
    for (int c = 0; c < 3; ++c) colours.layers[0].pixels.push_back(std::exp2(level + below(random)));
  }
  const std::vector<std::uint8_t> ocio = encodeForDisplay(colours, display);
  double worst = 0, sum = 0;
  for (int pixel = 0; pixel < colours.width; ++pixel) {
    double codes[3];
    applyDisplayLut(lut, &colours.layers[0].pixels[pixel * 3], codes);
    for (int c = 0; c < 3; ++c) {
      const double difference = std::abs(std::round(codes[c]) - ocio[pixel * 3 + c]);
      worst = std::max(worst, difference);
      sum += difference;
    }
  }
  const double mean = sum / (colours.width * 3);
  testing::Test::RecordProperty("worst", std::to_string(worst));
  std::cout << view << ": worst " << worst << " code values, mean " << mean << "\n";
  EXPECT_LE(worst, worstAllowed) << view;
  EXPECT_LE(mean, meanAllowed) << view;
}

TEST(PagePayload, LutMatchesOcioAcesView) { expectLutMatchesOcio("ACES SDR", 3, 5, 0.3); }
TEST(PagePayload, LutMatchesOcioStandardView) { expectLutMatchesOcio("Standard", 3, 2, 0.3); }
// Saturated colours far outside the display's gamut: the view clips a channel to 0, a kink
// between the LUT's nodes, so single codes may differ more; on average still well below one.
TEST(PagePayload, LutMatchesOcioOnSaturatedColoursOnAverage) { expectLutMatchesOcio("ACES SDR", 19, 30, 0.3); }

}  // namespace
}  // namespace twopass
