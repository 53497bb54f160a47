// Scenes and closed forms shared by the radiosity tests (REFERENCES.md).
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include "radiosity/radiosity_solver.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"
#include "scene/scene_builder.h"

namespace twopass::radiositytest {

inline Material diffuse(Rgb albedo, Rgb emission = Rgb(0.0f)) {
  Material m;
  m.baseColor = albedo;
  m.emission = emission;
  return m;
}

inline SceneDescription libraryScene(const std::string& relative) {
  return loadGltfScene(std::filesystem::path(TWOPASS_SOURCE_DIR) / relative);
}

// Howell: directly opposed parallel rectangles a x b at gap c.
inline double formFactorOpposed(double a, double b, double c) {
  const double X = a / c, Y = b / c, x2 = X * X, y2 = Y * Y;
  return 2.0 / (M_PI * X * Y) *
         (std::log(std::sqrt((1 + x2) * (1 + y2) / (1 + x2 + y2))) + X * std::sqrt(1 + y2) * std::atan(X / std::sqrt(1 + y2)) +
          Y * std::sqrt(1 + x2) * std::atan(Y / std::sqrt(1 + x2)) - X * std::atan(X) - Y * std::atan(Y));
}

// Howell: perpendicular rectangles sharing an edge of length l, from the w-wide to the h-wide one.
inline double formFactorPerpendicular(double l, double w, double h) {
  const double W = w / l, H = h / l, w2 = W * W, h2 = H * H, s = std::sqrt(h2 + w2);
  const double logTerm = std::log((1 + w2) * (1 + h2) / (1 + w2 + h2)) +
                         w2 * std::log(w2 * (1 + w2 + h2) / ((1 + w2) * (w2 + h2))) +
                         h2 * std::log(h2 * (1 + h2 + w2) / ((1 + h2) * (h2 + w2)));
  return 1.0 / (M_PI * W) * (W * std::atan(1 / W) + H * std::atan(1 / H) - s * std::atan(1 / s) + 0.25 * logTerm);
}

}  // namespace twopass::radiositytest
