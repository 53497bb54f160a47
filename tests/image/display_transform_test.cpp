// The shipped OCIO config and the display encoding: exact sRGB code values in the Standard
// view, the ACES tone scale's mid grey and roll-off, exposure, config precedence, errors.
#include "image/display_transform.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

#include "core/error.h"
#include "tests/image/test_support.h"

namespace twopass {
namespace {

using testing::ScratchFolder;

DisplaySettings shippedView(const std::string& view, float exposureStops = 0) {
  DisplaySettings display;
  display.ocioConfig = shippedOcioConfigPath();
  display.view = view;
  display.exposureStops = exposureStops;
  return display;
}

// The green code value of a uniform grey image.
int greyCode(float linear, const DisplaySettings& display) {
  return encodeForDisplay(testing::uniformImage(1, 1, linear, linear, linear), display)[1];
}

// IEC 61966-2-1.
double srgbEncode(double linear) {
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
}

std::string readText(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

// Restores $OCIO when a test that changes it ends.
class OcioEnvironment {
 public:
  OcioEnvironment() {
    if (const char* value = std::getenv("OCIO")) saved_ = value, hadValue_ = true;
  }
  ~OcioEnvironment() {
    if (hadValue_) setenv("OCIO", saved_.c_str(), 1);
    else unsetenv("OCIO");
  }

 private:
  std::string saved_;
  bool hadValue_ = false;
};

TEST(ShippedConfig, IsCopiedBesideTheExecutablesAndFoundThere) {
  const std::filesystem::path shipped = shippedOcioConfigPath();
  EXPECT_EQ(shipped, std::filesystem::path(TWOPASS_BINARY_DIR "/share/twopass/ocio/config.ocio").lexically_normal());
  EXPECT_EQ(readText(shipped), readText(TWOPASS_SOURCE_DIR "/config/ocio/config.ocio"));
}

TEST(ShippedConfig, ValidatesAndOffersAcesSdrFirstThenStandardAndRaw) {
  EXPECT_EQ(availableViews(shippedView("")), (std::vector<std::string>{"ACES SDR", "Standard", "Raw"}));
}

TEST(StandardView, MapsMiddleGreyTo118AndClipsAtOne) {
  const DisplaySettings standard = shippedView("Standard");
  EXPECT_EQ(greyCode(0.0f, standard), 0);
  EXPECT_EQ(greyCode(0.18f, standard), 118);  // 0.18 -> 0.4614 -> 117.65
  EXPECT_EQ(greyCode(1.0f, standard), 255);
  EXPECT_EQ(greyCode(8.0f, standard), 255);
  EXPECT_EQ(greyCode(-1.0f, standard), 0);
}

// Every channel follows the sRGB curve on its own: the Rec.709 -> ACES -> XYZ -> Rec.709
// round trip inside the view is the identity. OCIO's CPU path uses a fast power function,
// so allow one code value where the exact value sits near a rounding boundary.
TEST(StandardView, FollowsTheSrgbCurveChannelByChannel) {
  std::vector<float> rgb;
  for (int i = 0; i < 300; ++i) {
    const float linear = float(i) / 299.0f;
    rgb.insert(rgb.end(), {linear, linear * linear, 1.0f - linear});
  }
  const std::vector<std::uint8_t> codes = encodeForDisplay(testing::rgbImage(300, 1, rgb), shippedView("Standard"));
  int exact = 0;
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    const long expected = std::lround(255 * srgbEncode(rgb[i]));
    EXPECT_NEAR(codes[i], expected, 1) << "linear " << rgb[i];
    exact += codes[i] == expected;
  }
  EXPECT_GT(exact, int(rgb.size() * 98 / 100));
  const std::vector<std::uint8_t> red = encodeForDisplay(testing::uniformImage(1, 1, 1, 0, 0), shippedView("Standard"));
  EXPECT_EQ(red, (std::vector<std::uint8_t>{255, 0, 0}));
}

// ACES 1.0's tone scale puts scene 18% grey at 4.8 of 48 cd/m2 in the cinema reference, 10%
// of peak; the SDR video output keeps that relative level and adds a dim-surround gamma of
// 0.9811 (0.1^0.9811 = 0.104). sRGB encoding of 0.100 .. 0.104 gives codes 89 .. 91; the
// range below (display linear 0.09 .. 0.115) leaves room for the exact curve, not for a
// different one: the Standard view's 118 or no tone mapping's 46 fall outside.
TEST(AcesSdrView, PutsMiddleGreyNearTenPercentOfDisplayWhite) {
  const int code = greyCode(0.18f, shippedView("ACES SDR"));
  EXPECT_GE(code, 86);
  EXPECT_LE(code, 95);
}

TEST(AcesSdrView, IsMonotonicAndRollsOffHighlightsInsteadOfClipping) {
  const DisplaySettings aces = shippedView("ACES SDR");
  std::vector<float> rgb;
  for (int stop = -96; stop <= 48; ++stop) {  // 2^-12 .. 2^6 in eighth stops
    const float linear = std::exp2(float(stop) / 8);
    rgb.insert(rgb.end(), {linear, linear, linear});
  }
  const std::vector<std::uint8_t> codes = encodeForDisplay(testing::rgbImage(int(rgb.size() / 3), 1, rgb), aces);
  for (std::size_t i = 3; i < codes.size(); i += 3) EXPECT_GE(codes[i + 1], codes[i - 2]) << "linear " << rgb[i];
  EXPECT_EQ(greyCode(0.0f, aces), 0);
  // Linear 1 and 4 (a lit wall, a window) stay distinguishable below white; 64 reaches it.
  const int one = greyCode(1.0f, aces), four = greyCode(4.0f, aces);
  EXPECT_LT(one, four);
  EXPECT_LT(four, 255);
  EXPECT_EQ(greyCode(64.0f, aces), 255);
}

TEST(DisplayView, EmptyViewMeansTheDefaultAcesSdr) {
  const RenderedImage image = testing::rgbImage(3, 1, {0.05f, 0.1f, 0.2f, 0.18f, 0.18f, 0.18f, 3, 2, 1});
  EXPECT_EQ(encodeForDisplay(image, shippedView("")), encodeForDisplay(image, shippedView("ACES SDR")));
}

TEST(DisplayView, ExposureScalesTheLinearInputByTwoPerStop) {
  // Raw shows linear values directly: 0.25 at +1 stop is 0.5 -> 127.5 -> 128.
  EXPECT_EQ(greyCode(0.25f, shippedView("Raw", 1)), 128);
  EXPECT_EQ(greyCode(0.25f, shippedView("Raw", 0)), 64);     // 63.75
  EXPECT_EQ(greyCode(0.5f, shippedView("Raw", -1)), 64);
  // Applied before the view: 0.09 at +1 stop is middle grey in the Standard view.
  EXPECT_EQ(greyCode(0.09f, shippedView("Standard", 1)), 118);
  EXPECT_EQ(greyCode(0.09f, shippedView("ACES SDR", 1)), greyCode(0.18f, shippedView("ACES SDR")));
}

TEST(DisplayView, UnknownViewIsAnInputErrorListingTheViews) {
  try {
    greyCode(0.18f, shippedView("Filmic"));
    FAIL() << "no error";
  } catch (const InputError& error) {
    const std::string message = error.what();
    for (const char* name : {"Filmic", "ACES SDR", "Standard", "Raw"})
      EXPECT_NE(message.find(name), std::string::npos) << message;
  }
}

TEST(OcioConfig, BadOrMissingFileIsAnInputErrorNamingIt) {
  ScratchFolder folder;
  std::ofstream(folder / "broken.ocio") << "ocio_profile_version: 2.1\ndisplays: {sRGB: [ this is not yaml\n";
  for (const char* name : {"broken.ocio", "missing.ocio"}) {
    DisplaySettings display;
    display.ocioConfig = folder / name;
    try {
      greyCode(0.18f, display);
      FAIL() << "no error for " << name;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(name), std::string::npos) << error.what();
    }
  }
}

// A second valid config, told apart by its only view.
std::filesystem::path writeOtherConfig(const ScratchFolder& folder) {
  const std::filesystem::path path = folder / "other.ocio";
  std::ofstream(path) << R"(ocio_profile_version: 2.1
roles:
  default: linear
  scene_linear: linear
  data: linear
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  Monitor:
    - !<View> {name: Plain, colorspace: linear}
colorspaces:
  - !<ColorSpace> {name: linear, isdata: false}
)";
  return path;
}

TEST(OcioConfig, ExplicitConfigBeatsEnvironmentWhichBeatsShipped) {
  ScratchFolder folder;
  OcioEnvironment restoreAfterwards;
  const std::filesystem::path other = writeOtherConfig(folder);

  unsetenv("OCIO");
  EXPECT_EQ(resolveOcioConfigPath({}), shippedOcioConfigPath());
  setenv("OCIO", "", 1);  // empty counts as unset
  EXPECT_EQ(resolveOcioConfigPath({}), shippedOcioConfigPath());

  setenv("OCIO", other.c_str(), 1);
  EXPECT_EQ(resolveOcioConfigPath({}), other);
  EXPECT_EQ(availableViews({}), std::vector<std::string>{"Plain"});
  EXPECT_EQ(greyCode(0.25f, DisplaySettings{}), 64);  // a plain linear view

  DisplaySettings explicitShipped;
  explicitShipped.ocioConfig = shippedOcioConfigPath();
  EXPECT_EQ(resolveOcioConfigPath(explicitShipped), shippedOcioConfigPath());
  EXPECT_EQ(availableViews(explicitShipped).front(), "ACES SDR");
}

}  // namespace
}  // namespace twopass
