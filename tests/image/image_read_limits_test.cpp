// The image reader behind `twopass compare` (issue 26): a header claiming an absurd size is
// refused before its pixels are allocated, from a file and from memory (the fuzzer's entry).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/image_output.h"
#include "tests/image/test_support.h"
#include "tests/png_crc.h"

namespace twopass {
namespace {

uint32_t crc32(const uint8_t* data, size_t n) { return test::pngCrc32(data, n); }

// A PNG whose header claims width x height RGB pixels (IHDR, an empty IDAT, IEND).
std::vector<uint8_t> pngHeader(uint32_t width, uint32_t height) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  auto be32 = [&](uint32_t v) {
    for (int i = 3; i >= 0; --i) png.push_back(uint8_t(v >> (8 * i)));
  };
  auto chunk = [&](const char* type, const std::vector<uint8_t>& body) {
    be32(uint32_t(body.size()));
    const size_t start = png.size();
    png.insert(png.end(), type, type + 4);
    png.insert(png.end(), body.begin(), body.end());
    be32(crc32(&png[start], png.size() - start));
  };
  std::vector<uint8_t> ihdr;
  for (uint32_t v : {width, height})
    for (int i = 3; i >= 0; --i) ihdr.push_back(uint8_t(v >> (8 * i)));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});
  chunk("IHDR", ihdr);
  chunk("IDAT", {0x78, 0x9C, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01});
  chunk("IEND", {});
  return png;
}

std::string refusal(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(ImageReadLimits, AHundredThousandSquaredHeaderIsRefusedBeforeDecoding) {
  const std::vector<uint8_t> png = pngHeader(100000, 100000);
  const auto file = std::filesystem::path(TWOPASS_BINARY_DIR) / "image-read-limits-huge.png";
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  const std::string expected = "100000 x 100000 pixels of 3 channels is more than this reader takes";
  const std::string fromFile = refusal([&] { readImage(file); });
  EXPECT_NE(fromFile.find("image '" + file.string() + "': " + expected), std::string::npos) << fromFile;
  const std::string fromMemory = refusal([&] { readImageFromMemory(png.data(), png.size(), "huge.png"); });
  EXPECT_NE(fromMemory.find("image 'huge.png': " + expected), std::string::npos) << fromMemory;
  std::filesystem::remove(file);
}

TEST(ImageReadLimits, AnImageReadsFromMemoryAsFromItsFile) {
  const auto folder = std::filesystem::path(TWOPASS_BINARY_DIR);
  for (const char* name : {"image-read-limits-small.exr", "image-read-limits-small.png"}) {
    writeImage(testing::uniformImage(3, 2, 0.1f, 0.2f, 0.3f), folder / name, {});
    std::ifstream in(folder / name, std::ios::binary);
    const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const RenderedImage fromFile = readImage(folder / name);
    const RenderedImage fromMemory = readImageFromMemory(bytes.data(), bytes.size(), name);
    EXPECT_EQ(fromMemory.width, 3);
    EXPECT_EQ(fromMemory.height, 2);
    ASSERT_EQ(fromMemory.layers.size(), fromFile.layers.size()) << name;
    for (size_t k = 0; k < fromFile.layers.size(); ++k) EXPECT_EQ(fromMemory.layers[k].pixels, fromFile.layers[k].pixels);
    std::filesystem::remove(folder / name);
  }
  EXPECT_NE(refusal([] { readImageFromMemory(nullptr, 0, "empty.exr"); }).find("empty.exr"), std::string::npos);
}

// Found by tests/fuzz/fuzz_image (a leak): a PNG cut short inside a chunk. Bad input from a file
// and from memory; OpenImageIO's leak on this path is suppressed, with its reason, in
// core/sanitizer_options.cpp (the sanitizer build of this test checks the suppression holds).
TEST(ImageReadLimits, ATruncatedPngIsBadInput) {
  const auto file = std::filesystem::path(TWOPASS_SOURCE_DIR) / "tests" / "image" / "data" / "truncated.png";
  std::ifstream in(file, std::ios::binary);
  const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(bytes.size(), 100u);
  EXPECT_NE(refusal([&] { readImage(file); }).find("truncated.png"), std::string::npos);
  EXPECT_NE(refusal([&] { readImageFromMemory(bytes.data(), bytes.size(), "truncated.png"); }).find("truncated.png"),
            std::string::npos);
}

// Found by tests/fuzz/fuzz_image (out of memory): a 710-byte PNG whose tEXt chunk claims
// 1.87 GB, which libpng allocated (and `twopass compare` touched: 1.9 GB resident) before
// finding the file too short. Refused from its chunk lengths before libpng sees it.
TEST(ImageReadLimits, APngChunkLongerThanTheFileIsRefusedBeforeLibpngAllocatesIt) {
  const auto file = std::filesystem::path(TWOPASS_SOURCE_DIR) / "tests" / "image" / "data" / "huge-chunk.png";
  std::ifstream in(file, std::ios::binary);
  const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_EQ(bytes.size(), 710u);
  const std::string expected = "the PNG chunk at byte 54 claims 1870069784 bytes, more than the file holds (710 bytes)";
  const std::string fromFile = refusal([&] { readImage(file); });
  EXPECT_NE(fromFile.find(expected), std::string::npos) << fromFile;
  const std::string fromMemory = refusal([&] { readImageFromMemory(bytes.data(), bytes.size(), "huge-chunk.png"); });
  EXPECT_NE(fromMemory.find("image 'huge-chunk.png': " + expected), std::string::npos) << fromMemory;
}

// Found by tests/fuzz/fuzz_image (out of memory, 2 GB resident after some 300 mutated EXRs
// in one process; this one alone peaks at 137 MB in `twopass compare`): an EXR header cut off
// inside a corrupt channel list. Bad input.
TEST(ImageReadLimits, TheCorruptExrTheFuzzerStoppedAtIsBadInput) {
  const auto file =
      std::filesystem::path(TWOPASS_SOURCE_DIR) / "tests" / "image" / "data" / "fuzz-oom-corrupt-chlist.exr";
  EXPECT_NE(refusal([&] { readImage(file); }).find("cannot read image '" + file.string() + "'"), std::string::npos);
}

TEST(ImageReadLimits, OnlyOpenExrAndPngAreRead) {
  const std::vector<unsigned char> tiff = {'I', 'I', 42, 0, 8, 0, 0, 0, 0, 0};
  EXPECT_NE(refusal([&] { readImageFromMemory(tiff.data(), tiff.size(), "a.tif"); })
                .find("image 'a.tif' is neither an OpenEXR nor a PNG file"),
            std::string::npos);
}

}  // namespace
}  // namespace twopass
