// The material model of METHOD.md section 0: Lambertian, ideal mirror, smooth dielectric,
// each optionally emissive (Lambertian emitter, radiance in W/(m^2 sr)).
#pragma once

#include <cstdint>
#include <string>

#include "core/math.h"

namespace twopass {

enum class MaterialKind : uint8_t { Diffuse, Mirror, Dielectric };

struct Material {
  std::string name;
  MaterialKind kind = MaterialKind::Diffuse;
  // Diffuse albedo, mirror reflectance or dielectric tint (linear RGB), times the texture.
  Rgb baseColor{0.8f};
  int baseColorTexture = -1;  // index into SceneDescription::textures, -1 for none
  int baseColorTexCoord = 0;  // which TEXCOORD_n set the texture reads (only 0 is kept)
  Rgb emission{0.0f};         // emitted radiance, W/(m^2 sr)
  float ior = 1.5f;           // dielectric index of refraction (outside is 1)
  // Emitters emit from the front face only (CCW winding) unless double-sided.
  bool doubleSided = false;
  // The medium inside closed meshes of this material: an index into SceneDescription::media,
  // 0xFFFFFFFF for none (= kVacuum of media/medium.h, which materials/ may not include:
  // scripts/check-layers.sh).
  uint32_t interiorMedium = 0xFFFFFFFFu;

  bool isEmissive() const { return !isBlack(emission); }
  bool isSpecular() const { return kind != MaterialKind::Diffuse; }
  // Glass of index 1: light passes straight through (tinted by baseColor), so a path or a
  // shadow ray crosses it as if it were not there. The invisible boundary of a medium.
  bool isIndexMatchedBoundary() const { return kind == MaterialKind::Dielectric && ior == 1.0f; }
};

}  // namespace twopass
