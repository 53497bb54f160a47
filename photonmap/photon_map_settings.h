// The settings of Jensen's photon mapping (Jensen 1996, "Global illumination using photon
// maps"; the source lecture's photon-mapping slides), a baseline beside the two-pass method:
// photons traced from the lights into a global and a caustic map, radiance estimates from
// their k nearest photons, a final gather from the global map at the first diffuse hit.
#pragma once

#include <cstdint>

namespace twopass {

// The density estimate's kernel over the disk of the k nearest photons: Jensen's cone filter
// (k = 1: weight 1 - d / r, normalised by 1 - 2/3) or Epanechnikov's (1 - d^2 / r^2, by 1/2).
enum class PhotonFilter : uint8_t { Cone, Epanechnikov };

struct PhotonMapSettings {
  // Photons to store in each map (without a time budget: traced until this many are stored;
  // with one, at most this many). Cornell box and kitchen measurements: bench/PHOTONMAP.md.
  uint64_t globalPhotons = 200000;
  uint64_t causticPhotons = 100000;
  // The caustic pass stops after emitting this many times causticPhotons even if the map is
  // not full (scenes where little light reaches glass or mirrors).
  static constexpr uint64_t kCausticEmissionFactor = 40;
  // The global pass's cap likewise: a scene whose light mostly escapes (open to the sky) ends
  // with fewer photons instead of tracing forever.
  static constexpr uint64_t kGlobalEmissionFactor = 100;
  // Nearest photons per radiance estimate, within maxRadius. At equal time on the Cornell box
  // 10 and 20 measured alike, 50 twice their error (the queries cost the samples).
  int neighbours = 20;
  // Metres; 0: the scene's bounding diagonal / kDiagonalsPerRadius.
  float maxRadius = 0;
  static constexpr float kDiagonalsPerRadius = 25;
  PhotonFilter filter = PhotonFilter::Cone;
  // Bounces of one photon at most (Russian roulette by albedo ends most paths long before).
  int maxBounces = 64;
  double timeBudgetSeconds = 0;  // 0: by counts; else tracing stops once it is spent
  uint64_t seed = 1;
};

// Throws InputError naming the setting when it is out of range.
void validatePhotonMapSettings(const PhotonMapSettings& settings);

}  // namespace twopass
