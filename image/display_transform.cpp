#include "image/display_transform.h"

#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <system_error>

#include "core/error.h"
#include "image/beauty_rgb.h"

namespace OCIO = OCIO_NAMESPACE;

namespace twopass {
namespace {

namespace fs = std::filesystem;

// Where the config was found, for error messages ("... (from $OCIO)").
struct ConfigSource {
  fs::path path;
  std::string origin;
};

ConfigSource resolveConfigSource(const DisplaySettings& display) {
  if (!display.ocioConfig.empty()) return {display.ocioConfig, "given OCIO config"};
  if (const char* fromEnvironment = std::getenv("OCIO"); fromEnvironment && *fromEnvironment)
    return {fs::path(fromEnvironment), "OCIO config from $OCIO"};
  return {shippedOcioConfigPath(), "shipped OCIO config"};
}

OCIO::ConstConfigRcPtr loadConfig(const ConfigSource& source) {
  std::error_code error;
  if (!fs::is_regular_file(source.path, error))
    throw InputError(source.origin + " '" + source.path.string() + "' does not exist or is not a file");
  try {
    OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(source.path.c_str());
    config->validate();
    return config;
  } catch (const OCIO::Exception& exception) {
    throw InputError(source.origin + " '" + source.path.string() + "' is not usable: " + exception.what());
  }
}

std::vector<std::string> viewsOf(const OCIO::ConstConfigRcPtr& config, const char* displayName) {
  std::vector<std::string> views;
  const std::string defaultView = config->getDefaultView(displayName);
  if (!defaultView.empty()) views.push_back(defaultView);
  for (int index = 0; index < config->getNumViews(displayName); ++index) {
    std::string view = config->getView(displayName, index);
    if (view != defaultView) views.push_back(std::move(view));
  }
  return views;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + ("'" + name + "'");
  return text;
}

fs::path executableDirectory() {
  std::error_code error;
  const fs::path executable = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : executable.parent_path();
}

}  // namespace

fs::path shippedOcioConfigPath() {
  const fs::path relative = fs::path("share") / "twopass" / "ocio" / "config.ocio";
  std::vector<fs::path> candidates;
  if (const fs::path exeDir = executableDirectory(); !exeDir.empty()) {
    candidates.push_back(exeDir / relative);        // build tree: build/twopass
    candidates.push_back(exeDir / ".." / relative);  // installed: <prefix>/bin/twopass
  }
  candidates.push_back(TWOPASS_SHIPPED_OCIO_CONFIG);  // the source tree, recorded by CMake
  std::error_code error;
  for (const fs::path& candidate : candidates)
    if (fs::is_regular_file(candidate, error)) return candidate.lexically_normal();
  std::string tried;
  for (const fs::path& candidate : candidates) tried += " '" + candidate.string() + "'";
  throw SystemError("the OCIO config shipped with twopass is missing (looked at" + tried +
                    "); set $OCIO or pass a config explicitly");
}

fs::path resolveOcioConfigPath(const DisplaySettings& display) { return resolveConfigSource(display).path; }

std::vector<std::string> availableViews(const DisplaySettings& display) {
  const OCIO::ConstConfigRcPtr config = loadConfig(resolveConfigSource(display));
  return viewsOf(config, config->getDefaultDisplay());
}

std::vector<std::uint8_t> encodeForDisplay(const RenderedImage& image, const DisplaySettings& display) {
  const ConfigSource source = resolveConfigSource(display);
  const OCIO::ConstConfigRcPtr config = loadConfig(source);
  const std::string displayName = config->getDefaultDisplay();
  const std::vector<std::string> views = viewsOf(config, displayName.c_str());
  const std::string view = display.view.empty() ? config->getDefaultView(displayName.c_str()) : display.view;
  if (std::find(views.begin(), views.end(), view) == views.end())
    throw InputError("unknown view '" + view + "' for display '" + displayName + "' of " + source.origin + " '" +
                     source.path.string() + "'; available views: " + joined(views));

  std::vector<float> rgb = extractBeautyRgb(image, "image to display");
  const float exposureScale = std::exp2(display.exposureStops);
  for (float& value : rgb) value *= exposureScale;  // in linear, before the view
  try {
    const OCIO::ConstProcessorRcPtr processor = config->getProcessor(
        OCIO::ROLE_SCENE_LINEAR, displayName.c_str(), view.c_str(), OCIO::TRANSFORM_DIR_FORWARD);
    OCIO::PackedImageDesc description(rgb.data(), image.width, image.height, 3);
    processor->getDefaultCPUProcessor()->apply(description);
  } catch (const OCIO::Exception& exception) {
    throw InputError(source.origin + " '" + source.path.string() + "': cannot build the view '" + view +
                     "' from the scene_linear role: " + exception.what());
  }

  std::vector<std::uint8_t> codes(rgb.size());
  for (std::size_t index = 0; index < rgb.size(); ++index) {
    const float value = std::isnan(rgb[index]) ? 0.0f : std::clamp(rgb[index], 0.0f, 1.0f);
    codes[index] = std::uint8_t(std::lround(value * 255.0f));
  }
  return codes;
}

}  // namespace twopass
