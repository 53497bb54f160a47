// The flicker figures of bench/temporal_stability (bench/TEMPORAL.md): how much a sequence of
// frames changes from frame to frame where the scene itself does not, and how much a still
// camera's image varies over seeds. Images are packed RGB floats of one size.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace twopass::bench {

using RgbImage = std::vector<float>;  // width * height * 3

inline double luminance(const RgbImage& image, std::size_t pixel) {
  return 0.2126 * image[3 * pixel] + 0.7152 * image[3 * pixel + 1] + 0.0722 * image[3 * pixel + 2];
}

// The pixels where the scene is still: in a nearly noise-free sequence of the same frames
// (`guide`: the first-pass images, whose only per-frame randomness is the pixel jitter) the
// luminance changes by less than `tolerance` (relative) between every two successive frames,
// and is not black. A camera moving slowly leaves flat walls, the floor and the ceiling there;
// edges crossing pixels drop out.
inline std::vector<bool> stillPixels(const std::vector<RgbImage>& guide, double tolerance) {
  const std::size_t pixels = guide.front().size() / 3;
  std::vector<bool> still(pixels, true);
  for (std::size_t p = 0; p < pixels; ++p)
    for (std::size_t f = 0; f + 1 < guide.size() && still[p]; ++f) {
      const double a = luminance(guide[f], p), b = luminance(guide[f + 1], p);
      still[p] = a > 1e-4 && std::abs(b - a) < tolerance * a;
    }
  return still;
}

// Frame-to-frame change: sqrt(mean over successive frames and masked pixels of (Y_f+1 - Y_f)^2)
// divided by the mean Y there (Y: luminance). For independent noise of relative standard
// deviation s and a still scene this is sqrt(2) s; noise that stays put gives 0.
inline double frameToFrameChange(const std::vector<RgbImage>& frames, const std::vector<bool>& mask) {
  double squares = 0, sum = 0;
  std::size_t count = 0, values = 0;
  for (std::size_t f = 0; f + 1 < frames.size(); ++f)
    for (std::size_t p = 0; p < mask.size(); ++p) {
      if (!mask[p]) continue;
      const double a = luminance(frames[f], p), b = luminance(frames[f + 1], p);
      squares += (b - a) * (b - a);
      ++count;
    }
  for (const RgbImage& frame : frames)
    for (std::size_t p = 0; p < mask.size(); ++p)
      if (mask[p]) sum += luminance(frame, p), ++values;
  if (count == 0 || sum <= 0) return 0;
  return std::sqrt(squares / double(count)) / (sum / double(values));
}

// Temporal variance over frames of a camera standing still (independent seeds: the noise),
// relative: sqrt(mean over masked pixels of the per-pixel sample variance of Y) / mean Y.
inline double temporalNoise(const std::vector<RgbImage>& frames, const std::vector<bool>& mask) {
  const std::size_t pixels = frames.front().size() / 3, n = frames.size();
  double variance = 0, sum = 0;
  std::size_t used = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    if (!mask[p]) continue;
    ++used;
    double mean = 0, squares = 0;
    for (const RgbImage& frame : frames) mean += luminance(frame, p);
    mean /= double(n);
    for (const RgbImage& frame : frames) squares += (luminance(frame, p) - mean) * (luminance(frame, p) - mean);
    variance += squares / double(n - 1);
    sum += mean;
  }
  if (sum <= 0) return 0;
  return std::sqrt(variance / double(used)) / (sum / double(used));
}

// Whether the noise sticks to the screen: `a` and `b` are the same frames rendered with two base
// seeds (the same seeding scheme), so n_f = Y(a_f) - Y(b_f) is noise alone (the scene and any
// bias cancel). Returns the correlation of n_f and n_f+1 over masked pixels and successive
// frames: about 0 when every frame draws fresh noise, near 1 when the pattern stays put on the
// screen as the camera moves.
inline double noiseCorrelation(const std::vector<RgbImage>& a, const std::vector<RgbImage>& b,
                               const std::vector<bool>& mask) {
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t f = 0; f + 1 < a.size(); ++f)
    for (std::size_t p = 0; p < mask.size(); ++p) {
      if (!mask[p]) continue;
      const double now = luminance(a[f], p) - luminance(b[f], p);
      const double next = luminance(a[f + 1], p) - luminance(b[f + 1], p);
      ab += now * next, aa += now * now, bb += next * next;
    }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0;
}

}  // namespace twopass::bench
