// Small helpers shared by the image tests: scratch folders and images built from values.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "image/rendered_image.h"

namespace twopass::testing {

// A fresh folder per test, removed afterwards.
class ScratchFolder {
 public:
  ScratchFolder() {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("twopass_image_" + std::string(test->test_suite_name()) + "_" + test->name() + "_" +
             std::to_string(getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(path_)) names.push_back(entry.path().filename());
    return names;
  }

 private:
  std::filesystem::path path_;
};

// A beauty-only RGBA image whose every pixel has the given linear RGB (alpha 1).
inline RenderedImage uniformImage(int width, int height, float r, float g, float b) {
  RenderedImage image;
  image.width = width;
  image.height = height;
  ImageLayer beauty{"", {"R", "G", "B", "A"}, {}};
  for (int pixel = 0; pixel < width * height; ++pixel) beauty.pixels.insert(beauty.pixels.end(), {r, g, b, 1.0f});
  image.layers.push_back(beauty);
  return image;
}

// A beauty-only RGB image from explicit pixels (interleaved RGB).
inline RenderedImage rgbImage(int width, int height, std::vector<float> rgb) {
  RenderedImage image;
  image.width = width;
  image.height = height;
  image.layers.push_back(ImageLayer{"", {"R", "G", "B"}, std::move(rgb)});
  return image;
}

}  // namespace twopass::testing
