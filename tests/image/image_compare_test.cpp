// Image error metrics on images small enough to compute by hand.
#include "image/image_compare.h"

#include <cmath>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "tests/image/test_support.h"

namespace twopass {
namespace {

// 2 x 2, reference b and image a (R, G, B per pixel, row 0 first):
//   (0,0) b = (1, 1, 1)         a = (1, 1, 1)            squared errors 0, 0, 0
//   (1,0) b = (.5, .5, .5)      a = (.625, .5, .375)     1/64, 0, 1/64
//   (0,1) b = (0, 0, 0)         a = (.125, 0, 0)         1/64, 0, 0
//   (1,1) b = (2, 2, 2)         a = (2, 2, 3)            0, 0, 1
// All values are binary fractions, so every difference is exact.
RenderedImage handReference() { return testing::rgbImage(2, 2, {1, 1, 1, .5f, .5f, .5f, 0, 0, 0, 2, 2, 2}); }

RenderedImage handImage() {
  // Channels in another order and with an alpha that differs: only R, G, B by name count.
  RenderedImage image;
  image.width = image.height = 2;
  image.layers.push_back(ImageLayer{"", {"B", "A", "G", "R"},
                                    {1, 0.0f, 1, 1, .375f, 0.3f, .5f, .625f, 0, 0.7f, 0, .125f, 3, 0.1f, 2, 2}});
  image.layers.push_back(ImageLayer{"albedo", {"R", "G", "B"}, std::vector<float>(12, 9.0f)});  // ignored
  return image;
}

TEST(ImageCompare, MetricsOnAHandComputedImage) {
  const ImageComparison result = compareImages(handImage(), handReference());
  EXPECT_EQ(result.width, 2);
  EXPECT_EQ(result.height, 2);
  // 12 samples, sum of squared errors 3/64 + 1.
  EXPECT_NEAR(result.rmse, std::sqrt((3.0 / 64 + 1) / 12), 1e-12);  // 0.29536
  // (1/64)/(.25 + .01) twice, (1/64)/(0 + .01), 1/(4 + .01); epsilon 1e-2.
  const double relativeSum = 2 * (1.0 / 64) / 0.26 + (1.0 / 64) / 0.01 + 1 / 4.01;
  EXPECT_NEAR(result.relativeMse, relativeSum / 12, 1e-12);  // 0.161006
  // Means 11.625/12 and 10.5/12.
  EXPECT_NEAR(result.meanRelativeBias, (11.625 - 10.5) / 10.5, 1e-12);  // +10.71%
  // Per-pixel mean relative squared error: 0, 0.0401, 0.5208, 0.0831: the black pixel.
  EXPECT_EQ(result.worstX, 0);
  EXPECT_EQ(result.worstY, 1);
  EXPECT_NEAR(result.worstError, 1.5625 / 3, 1e-12);
  EXPECT_NEAR(result.worstValue, 0.125 / 3, 1e-12);
  EXPECT_EQ(result.worstReference, 0.0);
}

TEST(ImageCompare, IdenticalImagesHaveNoError) {
  const ImageComparison result = compareImages(handReference(), handReference());
  EXPECT_EQ(result.rmse, 0.0);
  EXPECT_EQ(result.relativeMse, 0.0);
  EXPECT_EQ(result.meanRelativeBias, 0.0);
  EXPECT_EQ(result.worstError, 0.0);
  EXPECT_EQ(result.worstX, 0);
  EXPECT_EQ(result.worstY, 0);
}

TEST(ImageCompare, UniformScalingShowsAsMeanBias) {
  // a = 1.1 b everywhere: bias +10%, relative error (0.1 b)^2 / (b^2 + eps).
  const ImageComparison result =
      compareImages(testing::uniformImage(4, 3, 1.1f, 1.1f, 1.1f), testing::uniformImage(4, 3, 1, 1, 1));
  EXPECT_NEAR(result.meanRelativeBias, 0.1, 1e-6);
  EXPECT_NEAR(result.relativeMse, 0.01 / 1.01, 1e-6);
  EXPECT_NEAR(result.rmse, 0.1, 1e-6);
}

TEST(ImageCompare, SizeMismatchOrMissingBeautyIsAnInputError) {
  EXPECT_THROW(compareImages(testing::uniformImage(2, 2, 1, 1, 1), testing::uniformImage(2, 3, 1, 1, 1)), InputError);
  RenderedImage noBeauty;
  noBeauty.width = noBeauty.height = 2;
  noBeauty.layers.push_back(ImageLayer{"albedo", {"R", "G", "B"}, std::vector<float>(12, 0.5f)});
  EXPECT_THROW(compareImages(noBeauty, handReference()), InputError);
  EXPECT_THROW(compareImages(handReference(), noBeauty), InputError);
}

TEST(ImageCompare, JsonParsesAndCarriesEveryField) {
  const ImageComparison result = compareImages(handImage(), handReference());
  const nlohmann::json json = nlohmann::json::parse(comparisonToJson(result));
  EXPECT_EQ(json.at("width").get<int>(), 2);
  EXPECT_EQ(json.at("height").get<int>(), 2);
  EXPECT_DOUBLE_EQ(json.at("rmse").get<double>(), result.rmse);
  EXPECT_DOUBLE_EQ(json.at("relativeMse").get<double>(), result.relativeMse);
  EXPECT_DOUBLE_EQ(json.at("relativeMseEpsilon").get<double>(), 1e-2);
  EXPECT_DOUBLE_EQ(json.at("meanRelativeBias").get<double>(), result.meanRelativeBias);
  EXPECT_EQ(json.at("worstX").get<int>(), 0);
  EXPECT_EQ(json.at("worstY").get<int>(), 1);
  EXPECT_DOUBLE_EQ(json.at("worstValue").get<double>(), result.worstValue);
  EXPECT_DOUBLE_EQ(json.at("worstReference").get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(json.at("worstError").get<double>(), result.worstError);
}

TEST(ImageCompare, NonFiniteNumbersBecomeJsonNull) {
  // A black reference: mean bias is 0/0.
  const ImageComparison result =
      compareImages(testing::uniformImage(2, 2, 0, 0, 0), testing::uniformImage(2, 2, 0, 0, 0));
  EXPECT_TRUE(std::isnan(result.meanRelativeBias));
  const nlohmann::json json = nlohmann::json::parse(comparisonToJson(result));
  EXPECT_TRUE(json.at("meanRelativeBias").is_null());
  EXPECT_EQ(json.at("rmse").get<double>(), 0.0);
}

TEST(ImageCompare, TextNamesEachMetric) {
  const std::string text = comparisonToText(compareImages(handImage(), handReference()));
  // Each up to the end of its number: "0.295363" alone would also pass 0.2953631.
  EXPECT_NE(text.find("\nRMSE:                0.295363\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nrelative MSE:        0.161006   (epsilon 0.01)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nmean relative bias:  +10.71%\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nworst pixel:         (0, 1) value "), std::string::npos) << text;
}

}  // namespace
}  // namespace twopass
