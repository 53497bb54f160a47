// EXR and PNG writing and reading: exact round trips, the file layout other tools see, the
// atomic replacement of existing files, and errors for bad paths and files.
#include "image/image_output.h"

#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"
#include "tests/image/test_support.h"

namespace twopass {
namespace {

using testing::ScratchFolder;

// Every layer kind the renderer writes, with values that a lossy or half-float path would
// change: negatives, 1e6, 1e-30 (a float denormal in half), and a value that needs 24 bits.
RenderedImage layeredImage(int width, int height) {
  RenderedImage image;
  image.width = width;
  image.height = height;
  const std::size_t pixels = std::size_t(width) * height;
  auto layer = [&](std::string name, std::vector<std::string> channels, float base) {
    ImageLayer result{std::move(name), std::move(channels), {}};
    for (std::size_t i = 0; i < pixels * result.channels.size(); ++i)
      result.pixels.push_back(base + float(i) * 0.0001220703125f + (i % 7 == 3 ? 16777215.0f : 0.0f));
    image.layers.push_back(result);
  };
  layer("", {"R", "G", "B", "A"}, 0.18f);
  image.layers[0].pixels[1] = -0.5f;
  image.layers[0].pixels[2] = 1e6f;
  image.layers[0].pixels[5] = 1e-30f;
  layer("albedo", {"R", "G", "B"}, 0.8f);
  layer("N", {"X", "Y", "Z"}, -1.0f);
  layer("Z", {"Z"}, 3.25f);
  layer("elements", {"id"}, 17.0f);
  layer("direct", {"R", "G", "B"}, 2.0f);
  image.metadata = {{"method", "twopass"},       {"spp", "64"},
                    {"seed", "12345"},           {"renderSeconds", "3.5"},
                    {"scene", "scenes/a room with spaces.gltf"}, {"camera", "Camera.001"}};
  return image;
}

void expectSameLayers(const RenderedImage& actual, const RenderedImage& expected) {
  ASSERT_EQ(actual.width, expected.width);
  ASSERT_EQ(actual.height, expected.height);
  ASSERT_EQ(actual.layers.size(), expected.layers.size());
  for (const ImageLayer& want : expected.layers) {
    const ImageLayer* got = actual.findLayer(want.name);
    ASSERT_NE(got, nullptr) << "layer '" << want.name << "' missing";
    EXPECT_EQ(got->channels, want.channels) << "layer '" << want.name << "'";
    EXPECT_EQ(got->pixels, want.pixels) << "layer '" << want.name << "'";  // bit-exact floats
  }
}

auto sorted(std::vector<std::pair<std::string, std::string>> pairs) {
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

TEST(ExrOutput, RoundTripKeepsEveryLayerAndMetadataExactly) {
  ScratchFolder folder;
  const RenderedImage image = layeredImage(5, 3);
  writeImage(image, folder / "frame.exr", {});
  const RenderedImage back = readImage(folder / "frame.exr");
  expectSameLayers(back, image);
  EXPECT_EQ(back.layers.front().name, "");  // the beauty first
  EXPECT_EQ(sorted(back.metadata), sorted(image.metadata));
}

TEST(ExrOutput, FileUsesStandardChannelNamesFloatAndStringAttributes) {
  ScratchFolder folder;
  writeImage(layeredImage(4, 2), folder / "frame.exr", {});
  auto input = OIIO::ImageInput::open((folder / "frame.exr").string());
  ASSERT_TRUE(input);
  const OIIO::ImageSpec& spec = input->spec();
  std::vector<std::string> names = spec.channelnames;
  std::sort(names.begin(), names.end());
  const std::vector<std::string> expected = {"A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z", "albedo.B", "albedo.G",
                                             "albedo.R", "direct.B", "direct.G", "direct.R", "elements.id"};
  EXPECT_EQ(names, expected);
  for (int channel = 0; channel < spec.nchannels; ++channel)
    EXPECT_EQ(spec.channelformat(channel), OIIO::TypeDesc::FLOAT) << spec.channelnames[channel];
  const OIIO::ParamValue* method = spec.find_attribute("twopass:method", OIIO::TypeDesc::STRING);
  ASSERT_NE(method, nullptr);
  EXPECT_EQ(method->get_string(), "twopass");
  EXPECT_EQ(spec.get_string_attribute("twopass:spp"), "64");
}

TEST(ExrOutput, WritingOverAnExistingFileReplacesItAndLeavesNoTemporary) {
  ScratchFolder folder;
  const std::filesystem::path path = folder / "frame.exr";
  writeImage(testing::uniformImage(3, 2, 0.1f, 0.2f, 0.3f), path, {});
  const RenderedImage replacement = layeredImage(6, 4);
  writeImage(replacement, path, {});
  expectSameLayers(readImage(path), replacement);
  EXPECT_EQ(folder.entries(), std::vector<std::string>{"frame.exr"});
}

// A file as a write killed a minute ago left it: no process holds it.
void writeAbandoned(const std::filesystem::path& file) {
  std::ofstream(file) << "cut short";
  std::filesystem::last_write_time(file, std::filesystem::file_time_type::clock::now() - std::chrono::minutes(1));
}

// What a write killed before its rename leaves is removed; other hidden files, and the
// temporaries of other outputs, are not.
TEST(ExrOutput, TemporariesOfAKilledWriteAreRemovedAndNothingElse) {
  ScratchFolder folder;
  const std::filesystem::path path = folder / "f.0003.exr";
  RenderedImage image = testing::uniformImage(3, 2, 0.1f, 0.2f, 0.3f);
  image.metadata = {{"frame", "3"}, {"sceneHash", "0123456789abcdef"}};
  writeImage(image, path, {});
  for (const char* name : {".f.0003.tmp-123-45-678.exr", ".f.0003.tmp-9-9-9.exr", ".f.0003.tmp-x.exr",
                           ".f.0004.tmp-123-45-678.exr", ".f.0003.tmp-123-45-678.png"})
    writeAbandoned(folder / name);
  EXPECT_EQ(removeTemporarySiblings(path), 2u);
  std::vector<std::string> left = folder.entries();
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{".f.0003.tmp-123-45-678.png", ".f.0003.tmp-x.exr",
                                            ".f.0004.tmp-123-45-678.exr", "f.0003.exr"}));
  EXPECT_EQ(sorted(readImageMetadata(path)), sorted(image.metadata));
}

// A temporary that a live writer holds (another task of a farm writing the same frame) is
// left alone however old it looks, and so is one written a moment ago: a writer locks its
// file right after creating it. Once the lock is gone the file is removed.
TEST(ExrOutput, TemporariesAWriterStillHoldsOrJustMadeAreLeftAlone) {
  ScratchFolder folder;
  const std::filesystem::path path = folder / "f.0003.exr";
  const std::filesystem::path held = folder / ".f.0003.tmp-123-45-678.exr", fresh = folder / ".f.0003.tmp-9-9-9.exr";
  writeAbandoned(held);
  std::ofstream(fresh) << "being written";
  const int writer = ::open(held.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(writer, 0);
  ASSERT_EQ(::flock(writer, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(removeTemporarySiblings(path), 0u);
  EXPECT_TRUE(std::filesystem::exists(held));
  EXPECT_TRUE(std::filesystem::exists(fresh));
  ::close(writer);  // the writer dies: the kernel drops its lock
  EXPECT_EQ(removeTemporarySiblings(path), 1u);
  EXPECT_EQ(folder.entries(), std::vector<std::string>{".f.0003.tmp-9-9-9.exr"});
}

// A write that fails half-way (the file-size limit stops it: unlike permissions, this holds
// for root too) must leave the old file untouched and remove its temporary file. Both
// formats: OIIO's own PNG writer would not even notice the failure.
class FailedWrite : public ::testing::TestWithParam<const char*> {};

TEST_P(FailedWrite, KeepsTheOldFileAndRemovesTheTemporary) {
  ScratchFolder folder;
  const std::string name = std::string("frame.") + GetParam();
  const std::filesystem::path path = folder / name;
  DisplaySettings display;
  display.ocioConfig = shippedOcioConfigPath();
  const RenderedImage old = testing::uniformImage(2, 2, 0.5f, 0.25f, 0.125f);
  writeImage(old, path, display);
  const RenderedImage oldAsRead = readImage(path);

  // Noise does not compress: 1 MB of float pixels (200 kB as PNG) against a 16 kB limit.
  RenderedImage large = testing::uniformImage(256, 256, 0, 0, 0);
  RandomStream random(7, 0, 0);
  for (float& value : large.layers[0].pixels) value = random.next1D();

  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previousHandler = std::signal(SIGXFSZ, SIG_IGN);  // get EFBIG instead of a signal
  rlimit limited = saved;
  limited.rlim_cur = 16 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
  bool threwSystemError = false;
  try {
    writeImage(large, path, display);
  } catch (const SystemError&) {
    threwSystemError = true;
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previousHandler);

  EXPECT_TRUE(threwSystemError);
  expectSameLayers(readImage(path), oldAsRead);
  EXPECT_EQ(folder.entries(), std::vector<std::string>{name});
}

INSTANTIATE_TEST_SUITE_P(ExrAndPng, FailedWrite, ::testing::Values("exr", "png"));

TEST(ExrOutput, WritingIntoAMissingFolderIsAnInputErrorAndCreatesNothing) {
  ScratchFolder folder;
  EXPECT_THROW(writeImage(testing::uniformImage(1, 1, 0, 0, 0), folder / "missing" / "x.exr", {}), InputError);
  EXPECT_TRUE(folder.entries().empty());
}

TEST(OutputPath, AcceptsExrAndPngInAnExistingFolder) {
  ScratchFolder folder;
  EXPECT_NO_THROW(validateOutputPath(folder / "a.exr"));
  EXPECT_NO_THROW(validateOutputPath(folder / "a.PNG"));
  std::ofstream(folder / "existing.exr") << "old";
  EXPECT_NO_THROW(validateOutputPath(folder / "existing.exr"));  // will be replaced
}

TEST(OutputPath, RejectsOtherFormatsFoldersAndMissingDirectories) {
  ScratchFolder folder;
  EXPECT_THROW(validateOutputPath(folder / "a.jpg"), InputError);
  EXPECT_THROW(validateOutputPath(folder / "noextension"), InputError);
  std::filesystem::create_directory(folder / "dir.exr");
  EXPECT_THROW(validateOutputPath(folder / "dir.exr"), InputError);
  EXPECT_THROW(validateOutputPath(folder / "missing" / "a.exr"), InputError);
  std::ofstream(folder / "file") << "x";
  EXPECT_THROW(validateOutputPath(folder / "file" / "a.exr"), InputError);
  try {
    validateOutputPath(folder / "a.tiff");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(".tiff"), std::string::npos) << error.what();
  }
}

TEST(ReadImage, MissingOrCorruptFilesAreInputErrorsNamingTheFile) {
  ScratchFolder folder;
  try {
    readImage(folder / "nothing.exr");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("nothing.exr"), std::string::npos) << error.what();
  }
  std::ofstream(folder / "garbage.exr") << "this is not an OpenEXR file";
  try {
    readImage(folder / "garbage.exr");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("garbage.exr"), std::string::npos) << error.what();
  }
}

TEST(PngOutput, WritesTheStandardViewAsRgbAndReadsBackAsTheBeauty) {
  ScratchFolder folder;
  // Linear 0, 0.18, 1 and 4 (clipped) in a row.
  RenderedImage image = testing::rgbImage(4, 1, {0, 0, 0, 0.18f, 0.18f, 0.18f, 1, 1, 1, 4, 4, 4});
  image.metadata = {{"method", "path"}};
  DisplaySettings display;
  display.ocioConfig = shippedOcioConfigPath();
  display.view = "Standard";
  writeImage(image, folder / "frame.png", display);
  EXPECT_EQ(folder.entries(), std::vector<std::string>{"frame.png"});

  auto input = OIIO::ImageInput::open((folder / "frame.png").string());
  ASSERT_TRUE(input);
  EXPECT_EQ(input->spec().nchannels, 3);
  EXPECT_EQ(input->spec().format, OIIO::TypeDesc::UINT8);
  std::vector<unsigned char> codes(12);
  ASSERT_TRUE(input->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, codes.data()));
  EXPECT_EQ(codes, (std::vector<unsigned char>{0, 0, 0, 118, 118, 118, 255, 255, 255, 255, 255, 255}));

  const RenderedImage back = readImage(folder / "frame.png");
  ASSERT_EQ(back.layers.size(), 1u);
  EXPECT_EQ(back.layers[0].channels, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_FLOAT_EQ(back.layers[0].pixels[3], 118.0f / 255.0f);
  EXPECT_EQ(back.metadata, image.metadata);
}

TEST(PngOutput, UnknownViewFailsBeforeAnyFileIsCreated) {
  ScratchFolder folder;
  DisplaySettings display;
  display.ocioConfig = shippedOcioConfigPath();
  display.view = "Filmic";
  EXPECT_THROW(writeImage(testing::uniformImage(2, 2, 1, 1, 1), folder / "frame.png", display), InputError);
  EXPECT_TRUE(folder.entries().empty());
}

}  // namespace
}  // namespace twopass
