// The sparse bookkeeping of pass 1 (pass1_solver.cpp). An iteration reaches a few thousand
// of the 1M patches of a large scene, but push-pull, the shooting table, the split scan and
// the cluster tables used to sweep every patch, element and cluster: about 50 ms an
// iteration on the country kitchen whatever its particle count. These sets say what can
// have changed, so each step visits only that.
//
// Push-pull on a patch whose trees received nothing (directly or through a cluster above),
// hold no unshot radiosity and (regular phase) no radiosity or irradiance writes back the
// values it read, bit for bit: so skipping it leaves the solution bit-identical to the full
// sweep. A patch split since its last visit is visited again (its new interior elements
// take their children's averages anew). The sums over patches skip only +0 terms.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "core/math.h"

namespace twopass {

class ElementHierarchy;

// RGB sums in double precision (deposits of one iteration).
struct Rgb64 {
  double r = 0, g = 0, b = 0;
  void add(Rgb c) { r += c.x; g += c.y; b += c.z; }
  Rgb over(float area) const { return {float(r / area), float(g / area), float(b / area)}; }
};

// Calls f(i) for every i < count with marks[i] != 0, in increasing order, skipping zero
// bytes eight at a time. Reads marks afresh at each step (f may grow the vector).
template <typename F>
void forEachMarked(const std::vector<uint8_t>& marks, size_t count, F&& f) {
  for (size_t i = 0; i < count;) {
    if (i + 8 <= count) {
      uint64_t word;
      std::memcpy(&word, marks.data() + i, 8);
      if (word == 0) {
        i += 8;
        continue;
      }
    }
    if (marks[i]) f(uint32_t(i));
    ++i;
  }
}

// Which patches push-pull must visit.
class PatchActivity {
 public:
  static constexpr uint8_t kUnshot = 1;  // an element of the patch's trees may hold unshot radiosity
  static constexpr uint8_t kLit = 2;     // an element may hold radiosity or irradiance

  void reset(size_t patchCount);  // no flags, nothing touched
  void clearFlags();               // before addFlags over every element; keeps the touched set
  void addFlags(uint32_t patch, uint8_t flags) { flags_[patch] |= flags; }
  // After a visit; visits of different patches may set theirs concurrently.
  void setFlags(uint32_t patch, uint8_t flags) { flags_[patch] = flags; }
  void touch(uint32_t patch) {  // received or was split: visit at the next push-pull
    if (!touched_[patch]) {
      touched_[patch] = 1;
      touchedList_.push_back(patch);
    }
  }
  // The touched patches and the live ones with a flag in `mask`, ascending; clears the touched set.
  void takeVisits(uint8_t mask, std::vector<uint32_t>& out);
  // After the visited patches set their flags: the live list holds the flagged patches again.
  void commit(const std::vector<uint32_t>& visited);
  void rebuildLive();  // after addFlags over every element

 private:
  std::vector<uint8_t> flags_, touched_;
  std::vector<uint32_t> touchedList_;
  std::vector<uint32_t> live_;  // ascending: patches with flags
  std::vector<uint32_t> scratch_;
};

// The cluster side of an iteration: deposits at clusters, the irradiance they pass down to
// their member patches, and the shot radiosity of each cluster (area average of its members'
// front roots) that the oracle reads.
class ClusterTables {
 public:
  void reset(size_t clusterCount);
  void receive(uint32_t cluster, Rgb power) {
    if (!receivedMark_[cluster]) {
      receivedMark_[cluster] = 1;
      receivedList_.push_back(cluster);
    }
    received_[cluster].add(power);
  }
  // Touches the member patches of every cluster that received this iteration (so push-pull
  // visits them).
  void touchReceivingPatches(const ElementHierarchy& h, PatchActivity& activity) const;
  // Irradiance reaching a cluster from its own deposits and its ancestors' (serial; memoised).
  Rgb irradianceOf(const ElementHierarchy& h, uint32_t cluster);
  const std::vector<uint32_t>& receivedClusters() const { return receivedList_; }
  // Clears the iteration's deposits (after push-pull read them).
  void endIteration();

  // Shot radiosity: all clusters (changedPatches null), or those above the given patches'
  // front roots (the only roots whose unshot radiosity changed).
  void updateRadiosity(const ElementHierarchy& h, const std::vector<Rgb>& elementUnshot,
                       const std::vector<uint32_t>* changedPatches);
  const std::vector<Rgb>& radiosity() const { return radiosity_; }

 private:
  std::vector<Rgb64> received_;
  std::vector<uint8_t> receivedMark_;
  std::vector<uint32_t> receivedList_;
  std::vector<Rgb> irradiance_;
  std::vector<uint32_t> irradianceStamp_;
  uint32_t stamp_ = 1;
  std::vector<Rgb> radiosity_;
  std::vector<uint32_t> dirty_;
  std::vector<uint8_t> dirtyMark_;
  std::vector<uint32_t> chain_;
};

}  // namespace twopass
