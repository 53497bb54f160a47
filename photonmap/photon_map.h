// A photon map: photons stored at diffuse hits, in a kd-tree (nanoflann) for the k nearest
// neighbours of a point, and Jensen's radiance estimate from them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/math.h"
#include "photonmap/photon_map_settings.h"

namespace twopass {

// Unit vectors in 32 bits (octahedral map, 16 bits a coordinate: error below 1e-4 rad).
uint32_t encodeUnitVector(Vec3 unit);
Vec3 decodeUnitVector(uint32_t code);

// 32 bytes. `direction`: where the photon travelled (towards the surface); `normal`: the
// surface's shading normal on the side the photon arrived from.
struct Photon {
  Vec3 position;
  Rgb power{0.0f};  // W
  uint32_t direction = 0;
  uint32_t normal = 0;
};

// How one estimate went, for tests and statistics.
struct PhotonEstimate {
  Rgb irradiance{0.0f};  // W/m^2: flux / area with the filter's weights
  int found = 0;         // photons within the disk, before the side tests
  int used = 0;          // of them, on this side of a surface facing the same way
  float radius = 0;      // of the disk the estimate divided by
};

class PhotonMap {
 public:
  PhotonMap();
  // Builds the kd-tree over `photons` (their order is kept: the tree is a function of it).
  explicit PhotonMap(std::vector<Photon> photons);
  PhotonMap(PhotonMap&&) noexcept;
  PhotonMap& operator=(PhotonMap&&) noexcept;
  ~PhotonMap();

  size_t size() const;
  const std::vector<Photon>& photons() const;
  size_t bytes() const;  // photons and tree

  // Irradiance at `point` on the side `normal` faces (unit, towards the viewer) from the k
  // nearest photons within maxRadius: photons from behind (direction . normal >= 0) or on a
  // surface facing another way (normal . normal < kNormalAgreement) are left out. The disk's
  // radius is the k-th photon's distance when k were found, else maxRadius (what a fixed
  // disk holds). The cone filter: weight 1 - d / r, divided by (1 - 2/3) pi r^2; Epanechnikov:
  // 1 - d^2 / r^2, divided by pi r^2 / 2.
  PhotonEstimate irradiance(Vec3 point, Vec3 normal, int neighbours, float maxRadius, PhotonFilter filter) const;
  static constexpr float kNormalAgreement = 0.9f;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace twopass
