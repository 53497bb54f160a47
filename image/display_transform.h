// From scene-linear renders to display code values through OpenColorIO: which config,
// which view, exposure. Used by the PNG writer and anything else that shows an image.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "image/rendered_image.h"

namespace twopass {

struct DisplaySettings {
  std::filesystem::path ocioConfig;  // empty -> $OCIO -> the config shipped with twopass
  std::string view;                  // empty -> the config's default view of its default display
  float exposureStops = 0;           // scales the linear image by 2^stops before the view
};

// The config twopass ships (config/ocio/config.ocio): the copy next to the executable
// (<exe dir>/share/twopass/ocio, or <exe dir>/../share/twopass/ocio when installed), else the
// source tree's copy recorded at compile time. Throws SystemError when neither exists.
std::filesystem::path shippedOcioConfigPath();

// Precedence: display.ocioConfig, then a non-empty $OCIO, then shippedOcioConfigPath().
std::filesystem::path resolveOcioConfigPath(const DisplaySettings& display);

// The views of the config's default display, default view first. InputError when the config
// cannot be loaded or does not validate (the message names the file).
std::vector<std::string> availableViews(const DisplaySettings& display);

// The beauty RGB of `image` (layer "", channels R, G, B) as 8-bit display code values,
// interleaved RGB, row 0 at the top: linear * 2^exposure -> scene_linear role -> the view
// of the default display -> clipped to [0, 1] -> rounded to 0..255. InputError for an unknown
// view (listing the available ones), a bad config, or an image without beauty RGB.
std::vector<std::uint8_t> encodeForDisplay(const RenderedImage& image, const DisplaySettings& display);

}  // namespace twopass
