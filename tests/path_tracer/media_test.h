// Per-pixel estimates of the path tracer for the media tests: samples traced one by one, so
// each pixel has its mean and the variance of that mean (for z-tests).
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "core/pixel_sampler.h"
#include "path_tracer/path_tracer.h"

namespace twopass::test {

struct PixelEstimate {
  double mean[3] = {0, 0, 0};
  double varianceOfMean[3] = {0, 0, 0};
};

// `samples` samples of every pixel; `each` (if set) sees every sample with its camera ray.
inline std::vector<PixelEstimate> estimatePixels(
    const RenderScene& scene, const Camera& camera, const PathTracerSettings& settings, int samples,
    const std::function<void(const PathSample&, const Ray&)>& each = {}) {
  const PinholeCamera pinhole(camera, settings.width, settings.height);
  const LightSampler lights(scene);
  const PathTracer tracer(scene, lights, pinhole, settings);
  std::vector<PixelEstimate> pixels(size_t(settings.width) * size_t(settings.height));
  for (int y = 0; y < settings.height; ++y) {
    for (int x = 0; x < settings.width; ++x) {
      double sum[3] = {0, 0, 0}, squares[3] = {0, 0, 0};
      for (int s = 0; s < samples; ++s) {
        const PathSample sample = tracer.trace(x, y, uint32_t(s));
        if (each) {
          // The tracer's first numbers place the sample on the film.
          PixelSampler sampler(settings.seed, uint64_t(y) * uint64_t(settings.width) + uint64_t(x), uint32_t(s));
          const Vec2 film = sampler.next2D();
          each(sample, pinhole.generateRay(float(x) + film.x, float(y) + film.y));
        }
        for (int c = 0; c < 3; ++c) {
          sum[c] += sample.radiance[c];
          squares[c] += double(sample.radiance[c]) * sample.radiance[c];
        }
      }
      PixelEstimate& e = pixels[size_t(y) * size_t(settings.width) + size_t(x)];
      for (int c = 0; c < 3; ++c) {
        e.mean[c] = sum[c] / samples;
        e.varianceOfMean[c] = std::max(0.0, squares[c] / samples - e.mean[c] * e.mean[c]) / (samples - 1);
      }
    }
  }
  return pixels;
}

// The z-scores of two independent estimates of the same image, pixel by pixel and channel
// by channel (pixels where both are exactly equal count as z = 0).
inline std::vector<double> zScores(const std::vector<PixelEstimate>& a, const std::vector<PixelEstimate>& b) {
  std::vector<double> z;
  for (size_t p = 0; p < a.size(); ++p) {
    for (int c = 0; c < 3; ++c) {
      const double difference = a[p].mean[c] - b[p].mean[c];
      const double variance = a[p].varianceOfMean[c] + b[p].varianceOfMean[c];
      z.push_back(variance > 0 ? difference / std::sqrt(variance) : (difference == 0 ? 0.0 : INFINITY));
    }
  }
  return z;
}

// The image means of two independent estimates, as one z-score per channel.
inline double imageMeanZ(const std::vector<PixelEstimate>& a, const std::vector<PixelEstimate>& b, int channel) {
  double difference = 0, variance = 0;
  for (size_t p = 0; p < a.size(); ++p) {
    difference += a[p].mean[channel] - b[p].mean[channel];
    variance += a[p].varianceOfMean[channel] + b[p].varianceOfMean[channel];
  }
  return difference / std::sqrt(variance);
}

}  // namespace twopass::test
