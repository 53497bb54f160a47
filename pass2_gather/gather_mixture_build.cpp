// The build of the gather mixture (gather_mixture.h): the leaf numbering, the records pass 2
// reads per vertex, the power sums and the per-receiver tables. The queries are in
// gather_mixture.cpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.h"
#include "pass2_gather/gather_mixture.h"

namespace twopass {

GatherMixture::GatherMixture(const Pass1Solution& solution) : solution_(&solution) {
  const std::vector<SurfaceElement>& elements = solution.hierarchy.elements();
  nodes_.resize(elements.size());
  for (size_t e = 0; e < elements.size(); ++e) nodes_[e].firstChild = elements[e].firstChild;
  numberLeaves();
  buildRecords();
  sumPowers();
  buildEntries();
  if (!solution.volumes.empty()) volumes_ = VolumeMixture(solution, *this);
}

void GatherMixture::buildRecords() {
  const ElementHierarchy& h = solution_->hierarchy;
  const std::vector<SurfaceElement>& elements = h.elements();
  elementRecords_.assign(elements.size(), {});
  for (uint32_t e = 0; e < elements.size(); ++e) {
    const ElementId id = ElementId::make(ElementKind::Surface, e);
    ElementRecord& r = elementRecords_[e];
    r.radiosity = solution_->radiosityOf(id);
    r.diffuse = h.patches()[elements[e].patch].diffuse ? 1 : 0;
    const Rgb reflected = solution_->reflectedRadiosityOf(id);
    const float share = luminance(reflected);
    if (r.diffuse && share > 0 && std::isfinite(share)) r.reflected = reflected;
    r.leafNumber = elementRegion_[e].begin & 0x3fffffffu;  // < element count, which ElementId keeps in 30 bits
    r.quad = h.patches()[elements[e].patch].isQuad ? 1 : 0;
    r.area = elements[e].area;
    const float irradiance = luminance(solution_->irradianceOf(id));
    r.irradiance = std::isfinite(irradiance) ? irradiance : 0.0f;
  }
}

void GatherMixture::numberLeaves() {
  const ElementHierarchy& h = solution_->hierarchy;
  const std::vector<SurfaceElement>& elements = h.elements();
  const std::vector<Cluster>& clusters = h.clusters();
  elementRegion_.assign(elements.size(), {});
  clusterRegion_.assign(clusters.size(), {});
  std::vector<uint8_t> numbered(elements.size(), 0);
  uint32_t next = 0;
  // Iterative depth-first walks (element trees and the cluster tree can be deep).
  std::vector<std::pair<uint32_t, bool>> stack;  // (element, children already pushed)
  auto numberTree = [&](uint32_t root) {
    stack.assign(1, {root, false});
    while (!stack.empty()) {
      auto [e, expanded] = stack.back();
      if (expanded || elements[e].isLeaf()) {
        stack.pop_back();
        if (elements[e].isLeaf()) elementRegion_[e].begin = next++;
        elementRegion_[e].end = next;
        numbered[e] = 1;
        continue;
      }
      stack.back().second = true;
      elementRegion_[e].begin = next;
      for (int k = 3; k >= 0; --k) stack.push_back({elements[e].firstChild + uint32_t(k), false});
    }
  };
  std::vector<std::pair<uint32_t, bool>> clusterStack;
  for (uint32_t top = 0; top < clusters.size(); ++top) {
    if (clusters[top].parent != kNoIndex) continue;
    clusterStack.assign(1, {top, false});
    while (!clusterStack.empty()) {
      auto [c, expanded] = clusterStack.back();
      const Cluster& cluster = clusters[c];
      if (expanded) {
        clusterStack.pop_back();
        clusterRegion_[c].end = next;
        continue;
      }
      clusterStack.back().second = true;
      clusterRegion_[c].begin = next;
      if (cluster.firstChild != kNoIndex) {
        clusterStack.push_back({cluster.firstChild + 1, false});
        clusterStack.push_back({cluster.firstChild, false});
      } else {
        for (uint32_t i = 0; i < cluster.patchCount; ++i) numberTree(h.clusterPatchOrder()[cluster.firstPatch + i]);
      }
    }
  }
  // Patches outside the clusters (specular, or clusters off) and back sides.
  for (uint32_t e = 0; e < elements.size(); ++e)
    if (elements[e].parent == kNoIndex && !numbered[e]) numberTree(e);
}

void GatherMixture::sumPowers() {
  const ElementHierarchy& h = solution_->hierarchy;
  const std::vector<SurfaceElement>& elements = h.elements();
  // Children are created after their parents: a backward sweep sees them first.
  for (size_t i = elements.size(); i-- > 0;) {
    const SurfaceElement& e = elements[i];
    if (e.isLeaf()) {
      nodes_[i].power = luminance(elementRecords_[i].reflected) * e.area;
    } else {
      float sum = 0;
      for (uint32_t k = 0; k < 4; ++k) sum += nodes_[e.firstChild + k].power;
      nodes_[i].power = sum;
    }
  }
  const std::vector<uint32_t>& order = h.clusterPatchOrder();
  clusterPowerPrefix_.assign(order.size() + 1, 0.0);
  std::vector<double> totalPrefix(order.size() + 1, 0.0);
  for (size_t i = 0; i < order.size(); ++i) {
    clusterPowerPrefix_[i + 1] = clusterPowerPrefix_[i] + double(nodes_[order[i]].power);
    const ElementId root = ElementId::make(ElementKind::Surface, order[i]);
    totalPrefix[i + 1] = totalPrefix[i] + double(h.patches()[order[i]].area) * luminance(solution_->radiosityOf(root));
  }
  // Reflected share of each cluster: its members' reflected over total power.
  const std::vector<Cluster>& clusters = h.clusters();
  clusterShare_.assign(clusters.size(), 0.0f);
  for (size_t c = 0; c < clusters.size(); ++c) {
    const size_t a = clusters[c].firstPatch, b = a + clusters[c].patchCount;
    const double total = totalPrefix[b] - totalPrefix[a];
    const float share = total > 0 ? float((clusterPowerPrefix_[b] - clusterPowerPrefix_[a]) / total) : 0.0f;
    clusterShare_[c] = share > kNegligibleShare ? std::min(share, 1.0f) : 0.0f;
  }
}

void GatherMixture::buildEntries() {
  const ElementHierarchy& h = solution_->hierarchy;
  const size_t elementCount = h.elements().size(), clusterCount = h.clusters().size();
  for (ElementRecord& r : elementRecords_) r.receiver = {};
  clusterReceivers_.assign(clusterCount, {});
  entries_.clear();
  specular_.clear();
  causticAtFirst_.clear();
  const std::vector<Link>& links = solution_->links.all();
  // Links are sorted by (receiver, source, flags): a receiver's links are one run, and its
  // links from one source (several flags) are adjacent.
  for (size_t first = 0; first < links.size();) {
    const ElementId receiver = links[first].receiver;
    size_t last = first;
    while (last < links.size() && links[last].receiver == receiver) ++last;
    const size_t start = entries_.size();
    double total = 0;
    for (size_t i = first; i < last; ++i) {
      const float w = linkWeight(links[i], receiver);
      if (!(w > 0)) continue;
      if (entries_.size() > start && entries_.back().source == links[i].source) {
        entries_.back().probability += w;
        entries_.back().irradiance += linkIrradiance(links[i], receiver);
      } else {
        const Region region = regionOf(links[i].source);
        MixtureEntry m{links[i].source, region.begin, region.end, w, 0, 0, 0, Rgb(0.0f)};
        if (isSpecularSource(links[i].source)) m.inverseArea = 1.0f / solution_->sourceArea(links[i].source);
        else m.inversePower = float(1.0 / reflectedPower(links[i].source));
        m.irradiance = linkIrradiance(links[i], receiver);
        entries_.push_back(m);
      }
      total += w;
    }
    const bool usable = (receiver.kind() == ElementKind::Surface && receiver.index() < elementCount) ||
                        (receiver.kind() == ElementKind::Cluster && receiver.index() < clusterCount);
    if (!(total > 0) || !usable) {
      entries_.resize(start);
    } else {
      // By region (outer regions first where two start together): areaDensityAt stops at the
      // first region that begins after the hit's leaf number.
      auto byRegion = [](const MixtureEntry& a, const MixtureEntry& b) {
        if (a.regionBegin != b.regionBegin) return a.regionBegin < b.regionBegin;
        if (a.regionEnd != b.regionEnd) return a.regionEnd > b.regionEnd;
        return a.source.bits < b.source.bits;
      };
      std::sort(entries_.begin() + std::ptrdiff_t(start), entries_.end(), byRegion);
      // The receiver's light from kLinkCaustic links (few receivers have any), at its first
      // entry: a gathering point reads one value per receiver of its chain.
      for (size_t i = first; i < last; ++i) {
        if (!(links[i].flags & kLinkCaustic) || !(linkWeight(links[i], receiver) > 0)) continue;
        causticAtFirst_.resize(entries_.size(), Rgb(0.0f));
        causticAtFirst_[start] += linkIrradiance(links[i], receiver);
      }
      double running = 0;
      for (size_t i = start; i < entries_.size(); ++i) {
        entries_[i].probability = float(entries_[i].probability / total);
        running += entries_[i].probability;
        entries_[i].cdf = float(running);
      }
      entries_.back().cdf = 1.0f;
      if (entries_.size() - start > kMaxEntriesPerReceiver)
        throw InputError("pass 1 solution: receiver " + std::to_string(receiver.bits) + " holds " +
                         std::to_string(entries_.size() - start) + " links, more than pass 2 takes (" +
                         std::to_string(kMaxEntriesPerReceiver) + ")");
      ReceiverRecord& record = receiver.kind() == ElementKind::Surface ? elementRecords_[receiver.index()].receiver
                                                                       : clusterReceivers_[receiver.index()];
      record.first = uint32_t(start);
      record.count = uint32_t(entries_.size() - start) & kMaxEntriesPerReceiver;
      // Cosine sampling only until mixture_learning.h learns the head's share.
      record.shareLevel = MixtureLearning::kShareLevels;
      record.weight = float(total);
      record.specularFirst = uint32_t(specular_.size());
      for (size_t i = start; i < entries_.size(); ++i)
        if (entries_[i].inverseArea > 0)
          specular_.push_back({h.elements()[entries_[i].source.index()].patch, entries_[i].probability});
      record.specularCount = uint32_t(specular_.size()) - record.specularFirst;
    }
    first = last;
  }
  entries_.shrink_to_fit();
  specular_.shrink_to_fit();
  if (!causticAtFirst_.empty()) causticAtFirst_.resize(entries_.size(), Rgb(0.0f));
  choices_.resize(entries_.size());
  for (size_t i = 0; i < entries_.size(); ++i) choices_[i] = {entries_[i].cdf, entries_[i].source};
  bounds_.resize(entries_.size());
  for (size_t i = 0; i < entries_.size(); ++i) {
    const MixtureEntry& m = entries_[i];
    bounds_[i] = {m.regionBegin, m.regionEnd, m.probability * m.inversePower, m.probability * m.inverseArea};
  }
  linkReceivers();
}

// Skip pointers: the nearest strict ancestor holding entries, so a gathering point walks
// only the receivers of its chain that matter. Back sides stop at their root (clusters
// hold front sides only).
void GatherMixture::linkReceivers() {
  const ElementHierarchy& h = solution_->hierarchy;
  const std::vector<Cluster>& clusters = h.clusters();
  std::vector<uint32_t> stack;
  for (uint32_t top = 0; top < clusters.size(); ++top) {
    if (clusters[top].parent != kNoIndex) continue;
    stack.assign(1, top);
    while (!stack.empty()) {
      const uint32_t c = stack.back();
      stack.pop_back();
      const uint32_t p = clusters[c].parent;
      if (p != kNoIndex)
        clusterReceivers_[c].up =
            clusterReceivers_[p].weight > 0 ? ElementId::make(ElementKind::Cluster, p) : clusterReceivers_[p].up;
      if (clusters[c].firstChild != kNoIndex) {
        stack.push_back(clusters[c].firstChild);
        stack.push_back(clusters[c].firstChild + 1);
      }
    }
  }
  const std::vector<SurfaceElement>& elements = h.elements();
  // Parents come before their children in the arena.
  for (uint32_t e = 0; e < elements.size(); ++e) {
    const SurfaceElement& element = elements[e];
    if (element.parent != kNoIndex) {
      const ReceiverRecord& parent = elementRecords_[element.parent].receiver;
      elementRecords_[e].receiver.up =
          parent.weight > 0 ? ElementId::make(ElementKind::Surface, element.parent) : parent.up;
    } else if (!element.backSide) {
      const uint32_t c = h.clusterOfPatch(element.patch);
      if (c != kNoIndex)
        elementRecords_[e].receiver.up =
            clusterReceivers_[c].weight > 0 ? ElementId::make(ElementKind::Cluster, c) : clusterReceivers_[c].up;
    }
  }
}

void GatherMixture::buildCornerValues() {
  corners_ = solution_->computeCornerValues();
  const ElementHierarchy& h = solution_->hierarchy;
  const size_t count = h.elements().size();
  // Per tree (a patch side): the area integral of the flat values over that of the
  // interpolation (each leaf's interpolation averages to the mean of its corners).
  std::vector<uint32_t> root(count);
  std::vector<Rgb> flat(count, Rgb(0.0f)), smooth(count, Rgb(0.0f));
  for (uint32_t e = 0; e < count; ++e) {  // parents come before their children
    const SurfaceElement& element = h.elements()[e];
    root[e] = element.parent == kNoIndex ? e : root[element.parent];
    if (!element.isLeaf() || corners_.offset[e] == kNoIndex) continue;
    const int n = h.patches()[element.patch].isQuad ? 4 : 3;
    Rgb mean(0.0f);
    for (int k = 0; k < n; ++k) mean += corners_.radiosity[corners_.offset[e] + uint32_t(k)];
    flat[root[e]] += solution_->reflectedRadiosityOf(ElementId::make(ElementKind::Surface, e)) * element.area;
    smooth[root[e]] += mean * (element.area / float(n));
  }
  // The interpolation is linear in a leaf's own corner slots: scaling them scales its reads.
  for (uint32_t e = 0; e < count; ++e) {
    if (corners_.offset[e] == kNoIndex) continue;
    const Rgb& f = flat[root[e]];
    const Rgb& m = smooth[root[e]];
    const Rgb scale(m.x > 0 ? f.x / m.x : 1.0f, m.y > 0 ? f.y / m.y : 1.0f, m.z > 0 ? f.z / m.z : 1.0f);
    const int n = h.patches()[h.elements()[e].patch].isQuad ? 4 : 3;
    for (int k = 0; k < n; ++k) corners_.radiosity[corners_.offset[e] + uint32_t(k)] *= scale;
  }
  for (uint32_t e = 0; e < count && e < elementRecords_.size(); ++e) elementRecords_[e].cornerOffset = corners_.offset[e];
}

size_t GatherMixture::bytesUsed() const {
  return entries_.capacity() * sizeof(MixtureEntry) +
         (elementRegion_.capacity() + clusterRegion_.capacity()) * sizeof(Region) +
         clusterShare_.capacity() * sizeof(float) + nodes_.capacity() * sizeof(TreeNode) +
         clusterReceivers_.capacity() * sizeof(ReceiverRecord) +
         elementRecords_.capacity() * sizeof(ElementRecord) + bounds_.capacity() * sizeof(EntryBounds) +
         choices_.capacity() * sizeof(EntryChoice) + specular_.capacity() * sizeof(SpecularEntry) +
         clusterPowerPrefix_.capacity() * sizeof(double) + causticAtFirst_.capacity() * sizeof(Rgb) +
         volumes_.bytesUsed();
}

}  // namespace twopass
