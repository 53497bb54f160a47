// Welding points in world space for the corner table (corner_values.cpp): an open-addressing
// cell map and a welder that merges points closer than a tolerance per axis. Internal to
// pass 1's smooth shading.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/math.h"
#include "core/rng.h"
#include "pass1_solution/element_hierarchy.h"

namespace twopass::welding {

// Open-addressing map from a 64-bit cell key to the head of a list (no per-entry
// allocation: the corner welders make millions of lookups).
class CellMap {
 public:
  explicit CellMap(size_t expected) {
    size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    keys_.assign(capacity, kEmpty);
    values_.assign(capacity, kNoIndex);
  }
  uint32_t find(uint64_t key) const {
    key = key == kEmpty ? 0 : key;
    for (size_t i = slot(key);; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == key) return values_[i];
      if (keys_[i] == kEmpty) return kNoIndex;
    }
  }
  // The value slot of `key`, created holding kNoIndex.
  uint32_t& at(uint64_t key) {
    key = key == kEmpty ? 0 : key;
    if (2 * (used_ + 1) > keys_.size()) grow();
    size_t i = slot(key);
    for (; keys_[i] != key && keys_[i] != kEmpty; i = (i + 1) & (keys_.size() - 1)) {
    }
    if (keys_[i] == kEmpty) {
      keys_[i] = key;
      ++used_;
    }
    return values_[i];
  }

 private:
  static constexpr uint64_t kEmpty = ~0ull;
  size_t slot(uint64_t key) const { return size_t(mix64(key)) & (keys_.size() - 1); }
  void grow() {
    std::vector<uint64_t> keys = std::move(keys_);
    std::vector<uint32_t> values = std::move(values_);
    keys_.assign(keys.size() * 2, kEmpty);
    values_.assign(keys.size() * 2, kNoIndex);
    used_ = 0;
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != kEmpty) at(keys[i]) = values[i];
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t used_ = 0;
};

inline uint64_t cellKey(int64_t x, int64_t y, int64_t z) {
  return mix64(mix64(mix64(uint64_t(x) ^ 0x9e37'79b9'7f4a'7c15ull) ^ uint64_t(y)) ^ uint64_t(z));
}

// Welds points closer than `tolerance` (per axis), in insertion order. Cells are much wider
// than the tolerance so that most lookups touch a single cell.
class PointWelder {
 public:
  PointWelder(float tolerance, size_t expected) : tolerance_(tolerance), cell_(32 * tolerance), heads_(expected) {}

  uint32_t find(Vec3 p) const {
    const int64_t lo[3] = {cellOf(p.x - tolerance_), cellOf(p.y - tolerance_), cellOf(p.z - tolerance_)};
    const int64_t hi[3] = {cellOf(p.x + tolerance_), cellOf(p.y + tolerance_), cellOf(p.z + tolerance_)};
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z)
          for (uint32_t v = heads_.find(cellKey(x, y, z)); v != kNoIndex; v = next_[v])
            if (std::fabs(positions_[v].x - p.x) <= tolerance_ && std::fabs(positions_[v].y - p.y) <= tolerance_ &&
                std::fabs(positions_[v].z - p.z) <= tolerance_)
              return v;
    return kNoIndex;
  }
  uint32_t insert(Vec3 p) {
    const uint32_t found = find(p);
    if (found != kNoIndex) return found;
    const uint32_t v = uint32_t(positions_.size());
    positions_.push_back(p);
    uint32_t& head = heads_.at(cellKey(cellOf(p.x), cellOf(p.y), cellOf(p.z)));
    next_.push_back(head);
    head = v;
    return v;
  }
  size_t size() const { return positions_.size(); }
  Vec3 position(uint32_t v) const { return positions_[v]; }

 private:
  int64_t cellOf(float x) const { return int64_t(std::floor(double(x) / double(cell_))); }
  float tolerance_, cell_;
  CellMap heads_;
  std::vector<uint32_t> next_;
  std::vector<Vec3> positions_;
};

}  // namespace twopass::welding
