// Per-pixel sums of the samples of a progressive render, resolved into a RenderedImage with
// the layers every method writes: beauty RGBA, named RGB layers (albedo, direct, ...), the
// normal N and the depth Z, and optionally one RGB layer holding each pixel's first sample
// (image/camera_render.h).
//
// Sums are doubles added in sample order, so a pixel's value does not depend on how the
// samples were split into passes or tiles; tiles write disjoint pixels, so threads need no
// locks.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/math.h"
#include "image/rendered_image.h"

namespace twopass {

class SampleAccumulator {
 public:
  // `rgbLayers`: the names of the RGB layers after the beauty, in the order samples give them;
  // `firstSampleLayer`: the name of a layer of first-sample values after Z (empty: none).
  SampleAccumulator(int width, int height, std::vector<std::string> rgbLayers, std::string firstSampleLayer = {})
      : width_(width), height_(height), names_(std::move(rgbLayers)), firstSampleName_(std::move(firstSampleLayer)),
        stride_(3 * (names_.size() + 2)),  // beauty, the named layers, normal
        sums_(stride_ * pixels()), depth_(pixels()), samples_(pixels()), depthSamples_(pixels()),
        firstSample_(firstSampleName_.empty() ? 0 : pixels()) {}

  size_t pixels() const { return size_t(width_) * size_t(height_); }

  // One sample: `beauty`, then one value per named layer; the normal and, if the sample hit
  // something, its depth.
  void add(size_t pixel, Rgb beauty, std::span<const Rgb> layers, Vec3 normal, bool hit, float depth) {
    double* s = &sums_[stride_ * pixel];
    auto addRgb = [&](size_t slot, Vec3 v) {
      for (int c = 0; c < 3; ++c) s[3 * slot + size_t(c)] += v[c];
    };
    addRgb(0, beauty);
    for (size_t l = 0; l < layers.size() && l < names_.size(); ++l) addRgb(l + 1, layers[l]);
    addRgb(names_.size() + 1, normal);
    if (hit) {
      depth_[pixel] += depth;
      depthSamples_[pixel] += 1;
    }
  }
  // One pixel's sums in place, for a loop that adds a run of its samples itself (the same
  // additions, in the same order, as add()): beauty, the named layers, the normal; the depth
  // sum and count over the samples that hit.
  size_t sumsPerPixel() const { return stride_; }
  double* sumsOf(size_t pixel) { return &sums_[stride_ * pixel]; }
  double& depthSumOf(size_t pixel) { return depth_[pixel]; }
  uint32_t& depthCountOf(size_t pixel) { return depthSamples_[pixel]; }
  void setFirstSampleValue(size_t pixel, Rgb value) {
    if (!firstSample_.empty()) firstSample_[pixel] = value;
  }
  // After a pass: the pixel now holds `count` samples.
  void setSampleCount(size_t pixel, uint32_t count) { samples_[pixel] = count; }

  // Means (normal: normalized sum; Z: mean over the samples that hit, infinity if none).
  RenderedImage resolve() const {
    const size_t n = pixels();
    RenderedImage image;
    image.width = width_;
    image.height = height_;
    ImageLayer beauty{"", {"R", "G", "B", "A"}, std::vector<float>(4 * n)};
    std::vector<ImageLayer> named;
    for (const std::string& name : names_) named.push_back({name, {"R", "G", "B"}, std::vector<float>(3 * n)});
    ImageLayer normal{"N", {"X", "Y", "Z"}, std::vector<float>(3 * n)};
    ImageLayer depth{"Z", {"Z"}, std::vector<float>(n)};
    for (size_t p = 0; p < n; ++p) {
      const double inv = samples_[p] > 0 ? 1.0 / samples_[p] : 0.0;
      const double* s = &sums_[stride_ * p];
      for (int c = 0; c < 3; ++c) {
        beauty.pixels[4 * p + size_t(c)] = float(s[c] * inv);
        for (size_t l = 0; l < named.size(); ++l) named[l].pixels[3 * p + size_t(c)] = float(s[3 * (l + 1) + size_t(c)] * inv);
      }
      beauty.pixels[4 * p + 3] = samples_[p] > 0 ? 1.0f : 0.0f;
      const double* ns = s + 3 * (names_.size() + 1);
      const double len = std::sqrt(ns[0] * ns[0] + ns[1] * ns[1] + ns[2] * ns[2]);
      if (len > 0)
        for (int c = 0; c < 3; ++c) normal.pixels[3 * p + size_t(c)] = float(ns[c] / len);
      depth.pixels[p] = depthSamples_[p] > 0 ? float(depth_[p] / depthSamples_[p]) : kInfinity;
    }
    image.layers.push_back(std::move(beauty));
    for (ImageLayer& layer : named) image.layers.push_back(std::move(layer));
    image.layers.push_back(std::move(normal));
    image.layers.push_back(std::move(depth));
    if (!firstSampleName_.empty()) {
      ImageLayer first{firstSampleName_, {"R", "G", "B"}, std::vector<float>(3 * n)};
      for (size_t p = 0; p < n; ++p)
        for (int c = 0; c < 3; ++c) first.pixels[3 * p + size_t(c)] = firstSample_[p][c];
      image.layers.push_back(std::move(first));
    }
    return image;
  }

 private:
  int width_, height_;
  std::vector<std::string> names_;
  std::string firstSampleName_;
  size_t stride_;
  std::vector<double> sums_, depth_;
  std::vector<uint32_t> samples_, depthSamples_;
  std::vector<Rgb> firstSample_;
};

}  // namespace twopass
