// A finished image in linear radiometric units with named layers and metadata: what every
// method hands to the writers (EXR, PNG) and what `twopass compare` reads back.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace twopass {

struct ImageLayer {
  // "" is the beauty layer (channels R, G, B, A); others e.g. "albedo" (R, G, B),
  // "N" (X, Y, Z), "Z" (a single channel "Z"), "elements", "direct", "indirect".
  std::string name;
  std::vector<std::string> channels;
  std::vector<float> pixels;  // interleaved, row 0 at the top, width * height * channels.size()
};

struct RenderedImage {
  int width = 0;
  int height = 0;
  std::vector<ImageLayer> layers;
  // Written as EXR string attributes prefixed "twopass:" (method, spp, seed,
  // renderSeconds, scene, camera, ...).
  std::vector<std::pair<std::string, std::string>> metadata;

  const ImageLayer* findLayer(const std::string& name) const {
    for (const ImageLayer& layer : layers)
      if (layer.name == name) return &layer;
    return nullptr;
  }
};

}  // namespace twopass
