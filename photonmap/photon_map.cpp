#include "photonmap/photon_map.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>

namespace twopass {
namespace {

float signNotZero(float v) { return v >= 0.0f ? 1.0f : -1.0f; }

uint32_t quantize(float v) {  // [-1, 1] -> [0, 65535]
  return uint32_t(std::lround((std::clamp(v, -1.0f, 1.0f) * 0.5f + 0.5f) * 65535.0f));
}
float dequantize(uint32_t q) { return float(q) / 65535.0f * 2.0f - 1.0f; }

// What nanoflann reads: the photons' positions.
struct PhotonCloud {
  std::vector<Photon> photons;
  size_t kdtree_get_point_count() const { return photons.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const {
    const Vec3& p = photons[i].position;
    return dim == 0 ? p.x : dim == 1 ? p.y : p.z;
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using PhotonTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PhotonCloud>, PhotonCloud, 3, uint32_t>;

// The k nearest within a radius: nanoflann's KNN result set whose worst distance starts at
// the radius (squared), so the search never opens cells beyond it.
class NearestWithin {
 public:
  NearestWithin(int capacity, float maxDistanceSquared, uint32_t* indices, float* distances)
      : capacity_(capacity), maxDistance_(maxDistanceSquared), indices_(indices), distances_(distances) {}
  size_t size() const { return size_t(count_); }
  bool full() const { return count_ == capacity_; }
  float worstDist() const { return full() ? distances_[count_ - 1] : maxDistance_; }
  bool addPoint(float distance, uint32_t index) {
    if (distance > worstDist()) return true;
    int i = std::min(count_, capacity_ - 1);
    // Ties go to the lower index, so the set never depends on the order cells are visited.
    while (i > 0 && (distances_[i - 1] > distance || (distances_[i - 1] == distance && indices_[i - 1] > index))) {
      distances_[i] = distances_[i - 1];
      indices_[i] = indices_[i - 1];
      --i;
    }
    distances_[i] = distance;
    indices_[i] = index;
    count_ = std::min(count_ + 1, capacity_);
    return true;
  }

 private:
  int capacity_;
  float maxDistance_;
  uint32_t* indices_;
  float* distances_;
  int count_ = 0;
};

constexpr int kMaxNeighbours = 4096;

}  // namespace

uint32_t encodeUnitVector(Vec3 v) {
  const float l1 = std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z);
  float x = v.x / l1, y = v.y / l1;
  if (v.z < 0.0f) {
    const float fx = (1.0f - std::fabs(y)) * signNotZero(x);
    y = (1.0f - std::fabs(x)) * signNotZero(y);
    x = fx;
  }
  return quantize(x) | (quantize(y) << 16);
}

Vec3 decodeUnitVector(uint32_t code) {
  float x = dequantize(code & 0xffffu), y = dequantize(code >> 16);
  const float z = 1.0f - std::fabs(x) - std::fabs(y);
  if (z < 0.0f) {
    const float fx = (1.0f - std::fabs(y)) * signNotZero(x);
    y = (1.0f - std::fabs(x)) * signNotZero(y);
    x = fx;
  }
  return normalize(Vec3{x, y, z});
}

struct PhotonMap::Index {
  PhotonCloud cloud;
  PhotonTree tree;
  explicit Index(std::vector<Photon> photons)
      : cloud{std::move(photons)}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
};

PhotonMap::PhotonMap() : PhotonMap(std::vector<Photon>{}) {}
PhotonMap::PhotonMap(std::vector<Photon> photons) : index_(std::make_unique<Index>(std::move(photons))) {}
PhotonMap::PhotonMap(PhotonMap&&) noexcept = default;
PhotonMap& PhotonMap::operator=(PhotonMap&&) noexcept = default;
PhotonMap::~PhotonMap() = default;

size_t PhotonMap::size() const { return index_->cloud.photons.size(); }
const std::vector<Photon>& PhotonMap::photons() const { return index_->cloud.photons; }
size_t PhotonMap::bytes() const {
  return index_->cloud.photons.capacity() * sizeof(Photon) + (size() > 0 ? index_->tree.usedMemory(index_->tree) : 0);
}

PhotonEstimate PhotonMap::irradiance(Vec3 point, Vec3 normal, int neighbours, float maxRadius,
                                     PhotonFilter filter) const {
  PhotonEstimate estimate;
  if (size() == 0 || neighbours < 1 || !(maxRadius > 0)) return estimate;
  const int k = std::min(neighbours, kMaxNeighbours);
  uint32_t indices[kMaxNeighbours];
  float distances[kMaxNeighbours];
  NearestWithin result(k, maxRadius * maxRadius, indices, distances);
  const float query[3] = {point.x, point.y, point.z};
  index_->tree.findNeighbors(result, query, nanoflann::SearchParams());
  estimate.found = int(result.size());
  if (estimate.found == 0) return estimate;
  const float radiusSquared = result.full() ? distances[k - 1] : maxRadius * maxRadius;
  if (!(radiusSquared > 0)) return estimate;
  const float radius = std::sqrt(radiusSquared);
  estimate.radius = radius;
  const std::vector<Photon>& photons = index_->cloud.photons;
  Rgb sum(0.0f);
  for (int i = 0; i < estimate.found; ++i) {
    const Photon& photon = photons[indices[i]];
    if (dot(decodeUnitVector(photon.direction), normal) >= 0.0f) continue;
    if (dot(decodeUnitVector(photon.normal), normal) < kNormalAgreement) continue;
    const float weight = filter == PhotonFilter::Cone ? 1.0f - std::sqrt(distances[i]) / radius
                                                      : 1.0f - distances[i] / radiusSquared;
    sum += photon.power * weight;
    ++estimate.used;
  }
  const float area = filter == PhotonFilter::Cone ? (1.0f - 2.0f / 3.0f) * kPi * radiusSquared
                                                  : 0.5f * kPi * radiusSquared;
  estimate.irradiance = sum / area;
  return estimate;
}

}  // namespace twopass
