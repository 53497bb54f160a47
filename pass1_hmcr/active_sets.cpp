#include "pass1_hmcr/active_sets.h"

#include <algorithm>
#include <iterator>

#include "pass1_solution/element_hierarchy.h"

namespace twopass {

void PatchActivity::reset(size_t patchCount) {
  flags_.assign(patchCount, 0);
  touched_.assign(patchCount, 0);
  touchedList_.clear();
  live_.clear();
}

void PatchActivity::clearFlags() {
  std::fill(flags_.begin(), flags_.end(), uint8_t(0));
  live_.clear();
}

void PatchActivity::takeVisits(uint8_t mask, std::vector<uint32_t>& out) {
  std::sort(touchedList_.begin(), touchedList_.end());
  scratch_.clear();
  for (uint32_t p : live_)
    if (flags_[p] & mask) scratch_.push_back(p);
  out.clear();
  std::set_union(touchedList_.begin(), touchedList_.end(), scratch_.begin(), scratch_.end(), std::back_inserter(out));
  for (uint32_t p : touchedList_) touched_[p] = 0;
  touchedList_.clear();
}

void PatchActivity::commit(const std::vector<uint32_t>& visited) {
  scratch_.clear();
  std::set_union(live_.begin(), live_.end(), visited.begin(), visited.end(), std::back_inserter(scratch_));
  live_.clear();
  for (uint32_t p : scratch_)
    if (flags_[p]) live_.push_back(p);
}

void PatchActivity::rebuildLive() {
  live_.clear();
  for (uint32_t p = 0; p < flags_.size(); ++p)
    if (flags_[p]) live_.push_back(p);
}

void ClusterTables::reset(size_t clusterCount) {
  received_.assign(clusterCount, Rgb64{});
  receivedMark_.assign(clusterCount, 0);
  receivedList_.clear();
  irradiance_.assign(clusterCount, Rgb(0.0f));
  irradianceStamp_.assign(clusterCount, 0);
  stamp_ = 1;
  radiosity_.assign(clusterCount, Rgb(0.0f));
  dirtyMark_.assign(clusterCount, 0);
}

void ClusterTables::touchReceivingPatches(const ElementHierarchy& h, PatchActivity& activity) const {
  for (uint32_t c : receivedList_) {
    const Cluster& cluster = h.clusters()[c];
    for (uint32_t i = cluster.firstPatch; i < cluster.firstPatch + cluster.patchCount; ++i)
      activity.touch(h.clusterPatchOrder()[i]);
  }
}

Rgb ClusterTables::irradianceOf(const ElementHierarchy& h, uint32_t cluster) {
  const auto& clusters = h.clusters();
  chain_.clear();
  for (uint32_t c = cluster; c != kNoIndex && irradianceStamp_[c] != stamp_; c = clusters[c].parent)
    chain_.push_back(c);
  // Top-down, as own + the parent's: the same sums as a sweep over all clusters.
  for (size_t k = chain_.size(); k-- > 0;) {
    const uint32_t c = chain_[k];
    const Rgb own = clusters[c].area > 0 ? received_[c].over(clusters[c].area) : Rgb(0.0f);
    irradiance_[c] = own + (clusters[c].parent != kNoIndex ? irradiance_[clusters[c].parent] : Rgb(0.0f));
    irradianceStamp_[c] = stamp_;
  }
  return irradiance_[cluster];
}

void ClusterTables::endIteration() {
  for (uint32_t c : receivedList_) {
    received_[c] = Rgb64{};
    receivedMark_[c] = 0;
  }
  receivedList_.clear();
  ++stamp_;
}

void ClusterTables::updateRadiosity(const ElementHierarchy& h, const std::vector<Rgb>& elementUnshot,
                                    const std::vector<uint32_t>* changedPatches) {
  const auto& clusters = h.clusters();
  auto update = [&](uint32_t c) {
    Rgb sum{0.0f};
    if (clusters[c].firstChild == kNoIndex) {
      for (uint32_t i = clusters[c].firstPatch; i < clusters[c].firstPatch + clusters[c].patchCount; ++i) {
        const uint32_t p = h.clusterPatchOrder()[i];
        sum += elementUnshot[p] * h.patches()[p].area;
      }
    } else {
      for (uint32_t k = 0; k < 2; ++k)
        sum += radiosity_[clusters[c].firstChild + k] * clusters[clusters[c].firstChild + k].area;
    }
    radiosity_[c] = clusters[c].area > 0 ? sum / clusters[c].area : Rgb(0.0f);
  };
  // Children follow their parents: bottom-up in decreasing index order.
  if (!changedPatches) {
    for (uint32_t c = uint32_t(clusters.size()); c-- > 0;) update(c);
    return;
  }
  dirty_.clear();
  for (uint32_t p : *changedPatches)
    for (uint32_t c = h.clusterOfPatch(p); c != kNoIndex && !dirtyMark_[c]; c = clusters[c].parent) {
      dirtyMark_[c] = 1;
      dirty_.push_back(c);
    }
  std::sort(dirty_.begin(), dirty_.end(), [](uint32_t a, uint32_t b) { return a > b; });
  for (uint32_t c : dirty_) {
    update(c);
    dirtyMark_[c] = 0;
  }
}

}  // namespace twopass
