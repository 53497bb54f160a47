// What the photon-map tests share: library scenes and small renders.
#pragma once

#include <filesystem>
#include <string>

#include "photonmap/photonmap_image.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass::photontest {

inline SceneDescription libraryScene(const std::string& relative) {
  return loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / relative);
}

inline PhotonMapImageSettings smallImage(int width, int height, int spp) {
  PhotonMapImageSettings settings;
  settings.width = width;
  settings.height = height;
  settings.samplesPerPixel = spp;
  return settings;
}

// The mean of channel c of the beauty over pixels [x0, x1) x [y0, y1).
inline double regionMean(const RenderedImage& image, int x0, int y0, int x1, int y1, int c = 0) {
  double sum = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) sum += image.layers[0].pixels[4 * (size_t(y) * size_t(image.width) + size_t(x)) + size_t(c)];
  return sum / double((x1 - x0) * (y1 - y0));
}

}  // namespace twopass::photontest
