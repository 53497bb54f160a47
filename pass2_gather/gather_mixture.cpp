#include "pass2_gather/gather_mixture.h"

#include <algorithm>
#include <cmath>

namespace twopass {

namespace {

// Reflected shares below this are float rounding of B - E (a float holds ~7 digits).
constexpr float kNegligibleShare = 1e-5f;

}  // namespace

GatherMixture::GatherMixture(const Pass1Solution& solution) : solution_(&solution) {
  const std::vector<SurfaceElement>& elements = solution.hierarchy.elements();
  firstChild_.resize(elements.size());
  for (size_t e = 0; e < elements.size(); ++e) firstChild_[e] = elements[e].firstChild;
  numberLeaves();
  sumPowers();
  buildEntries();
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
  elementPower_.assign(elements.size(), 0.0f);
  // Children are created after their parents: a backward sweep sees them first.
  for (size_t i = elements.size(); i-- > 0;) {
    const SurfaceElement& e = elements[i];
    if (e.isLeaf()) {
      const ElementId id = ElementId::make(ElementKind::Surface, uint32_t(i));
      const float share = h.patches()[e.patch].diffuse ? luminance(solution_->reflectedRadiosityOf(id)) : 0.0f;
      elementPower_[i] = share > 0 && std::isfinite(share) ? share * e.area : 0.0f;
    } else {
      float sum = 0;
      for (uint32_t k = 0; k < 4; ++k) sum += elementPower_[e.firstChild + k];
      elementPower_[i] = sum;
    }
  }
  const std::vector<uint32_t>& order = h.clusterPatchOrder();
  clusterPowerPrefix_.assign(order.size() + 1, 0.0);
  std::vector<double> totalPrefix(order.size() + 1, 0.0);
  for (size_t i = 0; i < order.size(); ++i) {
    clusterPowerPrefix_[i + 1] = clusterPowerPrefix_[i] + double(elementPower_[order[i]]);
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
  std::vector<uint32_t> elementCounts(elementCount, 0), clusterCounts(clusterCount, 0);
  elementWeight_.assign(elementCount, 0.0f);
  clusterWeight_.assign(clusterCount, 0.0f);
  entries_.clear();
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
      double running = 0;
      for (size_t i = start; i < entries_.size(); ++i) {
        entries_[i].probability = float(entries_[i].probability / total);
        running += entries_[i].probability;
        entries_[i].cdf = float(running);
      }
      entries_.back().cdf = 1.0f;
      const uint32_t n = uint32_t(entries_.size() - start);
      if (receiver.kind() == ElementKind::Surface) {
        elementCounts[receiver.index()] = n;
        elementWeight_[receiver.index()] = float(total);
      } else {
        clusterCounts[receiver.index()] = n;
        clusterWeight_[receiver.index()] = float(total);
      }
    }
    first = last;
  }
  // Receivers arrive in id order, elements before clusters: the offsets are prefix sums.
  elementOffset_.assign(elementCount + 1, 0);
  for (size_t e = 0; e < elementCount; ++e) elementOffset_[e + 1] = elementOffset_[e] + elementCounts[e];
  clusterOffset_.assign(clusterCount + 1, elementOffset_[elementCount]);
  for (size_t c = 0; c < clusterCount; ++c) clusterOffset_[c + 1] = clusterOffset_[c] + clusterCounts[c];
  entries_.shrink_to_fit();
  linkReceivers();
}

// Skip pointers: the nearest strict ancestor holding entries, so a gathering point walks
// only the receivers of its chain that matter. Back sides stop at their root (clusters
// hold front sides only).
void GatherMixture::linkReceivers() {
  const ElementHierarchy& h = solution_->hierarchy;
  const std::vector<Cluster>& clusters = h.clusters();
  clusterUp_.assign(clusters.size(), ElementId{});
  std::vector<uint32_t> stack;
  for (uint32_t top = 0; top < clusters.size(); ++top) {
    if (clusters[top].parent != kNoIndex) continue;
    stack.assign(1, top);
    while (!stack.empty()) {
      const uint32_t c = stack.back();
      stack.pop_back();
      const uint32_t p = clusters[c].parent;
      if (p != kNoIndex) clusterUp_[c] = clusterWeight_[p] > 0 ? ElementId::make(ElementKind::Cluster, p) : clusterUp_[p];
      if (clusters[c].firstChild != kNoIndex) {
        stack.push_back(clusters[c].firstChild);
        stack.push_back(clusters[c].firstChild + 1);
      }
    }
  }
  const std::vector<SurfaceElement>& elements = h.elements();
  elementUp_.assign(elements.size(), ElementId{});
  // Parents come before their children in the arena.
  for (uint32_t e = 0; e < elements.size(); ++e) {
    const SurfaceElement& element = elements[e];
    if (element.parent != kNoIndex) {
      elementUp_[e] = elementWeight_[element.parent] > 0 ? ElementId::make(ElementKind::Surface, element.parent)
                                                         : elementUp_[element.parent];
    } else if (!element.backSide) {
      const uint32_t c = h.clusterOfPatch(element.patch);
      if (c != kNoIndex) elementUp_[e] = clusterWeight_[c] > 0 ? ElementId::make(ElementKind::Cluster, c) : clusterUp_[c];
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
}

GatherMixture::Region GatherMixture::regionOf(ElementId id) const {
  if (!id.valid()) return {};
  if (id.kind() == ElementKind::Surface && id.index() < elementRegion_.size()) return elementRegion_[id.index()];
  if (id.kind() == ElementKind::Cluster && id.index() < clusterRegion_.size()) return clusterRegion_[id.index()];
  return {};
}

double GatherMixture::reflectedPower(ElementId id) const {
  if (!id.valid()) return 0;
  if (id.kind() == ElementKind::Surface && id.index() < elementPower_.size()) return elementPower_[id.index()];
  if (id.kind() == ElementKind::Cluster && id.index() < clusterRegion_.size()) {
    const Cluster& c = solution_->hierarchy.clusters()[id.index()];
    return clusterPowerPrefix_[c.firstPatch + c.patchCount] - clusterPowerPrefix_[c.firstPatch];
  }
  return 0;
}

float GatherMixture::reflectedShare(ElementId source) const {
  if (source.kind() == ElementKind::Surface) {
    const float total = luminance(solution_->radiosityOf(source));
    const float share = total > 0 ? luminance(solution_->reflectedRadiosityOf(source)) / total : 0.0f;
    // B = E + rho H is stored rounded: a black emitter's B - E is rounding noise, not light.
    return share > kNegligibleShare ? share : 0.0f;
  }
  if (source.kind() == ElementKind::Cluster) return clusterShare_[source.index()];
  return 0.0f;  // punctual lights (direct light only) and volume elements (not handled)
}

bool GatherMixture::isSpecularSource(ElementId source) const {
  return source.valid() && source.kind() == ElementKind::Surface &&
         source.index() < solution_->hierarchy.elements().size() &&
         !solution_->hierarchy.patches()[solution_->hierarchy.elements()[source.index()].patch].diffuse;
}

float GatherMixture::linkWeight(const Link& link, ElementId receiver) const {
  if (!link.source.valid()) return 0.0f;
  const ElementKind kind = link.source.kind();
  if (kind != ElementKind::Surface && kind != ElementKind::Cluster) return 0.0f;
  const bool specular = (link.flags & kLinkSpecular) != 0;
  // A specular link names the mirror or glass it came through (older solutions named the
  // emitter: such links are left out, as they were then).
  if (specular != isSpecularSource(link.source)) return 0.0f;
  if (!specular && !(reflectedPower(link.source) > 0)) return 0.0f;  // nothing to aim at
  if (!(solution_->sourceArea(link.source) > 0)) return 0.0f;
  const float receiverArea = solution_->sourceArea(receiver);
  if (!(receiverArea > 0)) return 0.0f;
  const float share = specular ? 1.0f : reflectedShare(link.source);
  const float w = luminance(link.power) * share / receiverArea;
  return w > 0 && std::isfinite(w) ? w : 0.0f;
}

Rgb GatherMixture::linkIrradiance(const Link& link, ElementId receiver) const {
  const bool specular = (link.flags & kLinkSpecular) != 0;
  return link.power * ((specular ? 1.0f : reflectedShare(link.source)) / solution_->sourceArea(receiver));
}

std::span<const MixtureEntry> GatherMixture::entriesOf(ElementId receiver) const {
  if (!receiver.valid()) return {};
  if (receiver.kind() == ElementKind::Surface && receiver.index() + 1 < elementOffset_.size())
    return {entries_.data() + elementOffset_[receiver.index()], entries_.data() + elementOffset_[receiver.index() + 1]};
  if (receiver.kind() == ElementKind::Cluster && receiver.index() + 1 < clusterOffset_.size())
    return {entries_.data() + clusterOffset_[receiver.index()], entries_.data() + clusterOffset_[receiver.index() + 1]};
  return {};
}

void GatherMixture::sourcesAt(ElementId leaf, GatherSources& out) const {
  out.count = 0;
  if (!leaf.valid() || leaf.kind() != ElementKind::Surface || leaf.index() >= elementWeight_.size()) return;
  double total = 0;
  // The skip pointers already stop back sides at their root (clusters hold front sides only).
  const float leafWeight = elementWeight_[leaf.index()];
  ElementId id = leafWeight > 0 ? leaf : elementUp_[leaf.index()];
  for (; id.valid() && out.count < GatherSources::kMaxReceivers;
       id = id.kind() == ElementKind::Surface ? elementUp_[id.index()] : clusterUp_[id.index()]) {
    const bool isElement = id.kind() == ElementKind::Surface;
    const float w = isElement ? elementWeight_[id.index()] : clusterWeight_[id.index()];
    const std::vector<uint32_t>& offsets = isElement ? elementOffset_ : clusterOffset_;
    GatherSources::Receiver& r = out.receivers[size_t(out.count++)];
    r.first = offsets[id.index()];
    r.count = offsets[id.index() + 1] - r.first;
    r.probability = w;
    total += w;
  }
  double running = 0;
  for (int i = 0; i < out.count; ++i) {
    GatherSources::Receiver& r = out.receivers[size_t(i)];
    r.probability = float(r.probability / total);
    running += r.probability;
    r.cdf = float(running);
  }
  if (out.count > 0) out.receivers[size_t(out.count - 1)].cdf = 1.0f;
}

const MixtureEntry& GatherMixture::pick(const GatherSources& sources, float u) const {
  int r = 0;
  while (r + 1 < sources.count && !(u < sources.receivers[size_t(r)].cdf)) ++r;
  const GatherSources::Receiver& receiver = sources.receivers[size_t(r)];
  const float below = receiver.cdf - receiver.probability;
  const float v = std::clamp((u - below) / receiver.probability, 0.0f, 1.0f);
  const MixtureEntry* begin = entries_.data() + receiver.first;
  const MixtureEntry* end = begin + receiver.count;
  const MixtureEntry* it =
      std::upper_bound(begin, end, v, [](float value, const MixtureEntry& m) { return value < m.cdf; });
  return it == end ? *(end - 1) : *it;
}

bool GatherMixture::samplePoint(ElementId source, float uChoice, Vec2 uPoint, Vec3* point, ElementId* leaf) const {
  const ElementHierarchy& h = solution_->hierarchy;
  double u = std::clamp(double(uChoice), 0.0, 1.0);
  uint32_t e;
  if (source.kind() == ElementKind::Cluster) {
    const Cluster& c = h.clusters()[source.index()];
    const double lo = clusterPowerPrefix_[c.firstPatch], hi = clusterPowerPrefix_[c.firstPatch + c.patchCount];
    if (!(hi > lo)) return false;
    const double target = lo + u * (hi - lo);
    const auto first = clusterPowerPrefix_.begin() + c.firstPatch + 1;
    const auto last = clusterPowerPrefix_.begin() + c.firstPatch + c.patchCount;
    size_t slot = size_t(std::upper_bound(first, last, target) - clusterPowerPrefix_.begin()) - 1;
    // Skip members without power (a target on a boundary could land on one).
    while (slot + 1 < size_t(c.firstPatch + c.patchCount) && !(clusterPowerPrefix_[slot + 1] > clusterPowerPrefix_[slot]))
      ++slot;
    const double width = clusterPowerPrefix_[slot + 1] - clusterPowerPrefix_[slot];
    if (!(width > 0)) return false;
    u = std::clamp((target - clusterPowerPrefix_[slot]) / width, 0.0, 1.0);
    e = h.clusterPatchOrder()[slot];
  } else if (source.kind() == ElementKind::Surface) {
    e = source.index();
    if (isSpecularSource(source)) {  // uniform on the mirror / glass patch
      Vec2 st = uPoint;
      if (!h.patches()[h.elements()[e].patch].isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
      *point = h.elementPoint(e, st);
      *leaf = source;
      return true;
    }
  } else {
    return false;
  }
  if (!(elementPower_[e] > 0)) return false;
  while (firstChild_[e] != kNoIndex) {
    const uint32_t child = firstChild_[e];
    float total = 0;
    for (uint32_t k = 0; k < 4; ++k) total += elementPower_[child + k];
    const double target = u * double(total);
    double below = 0;
    uint32_t k = 0;
    // The last child with power takes what rounding leaves over.
    uint32_t lastWithPower = 0;
    for (uint32_t j = 0; j < 4; ++j)
      if (elementPower_[child + j] > 0) lastWithPower = j;
    for (; k < lastWithPower; ++k) {
      const double p = elementPower_[child + k];
      if (p > 0 && target < below + p) break;
      below += p;
    }
    const double p = elementPower_[child + k];
    u = std::clamp((target - below) / p, 0.0, 1.0);
    e = child + k;
  }
  Vec2 st = uPoint;
  if (!h.patches()[h.elements()[e].patch].isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
  *point = h.elementPoint(e, st);
  *leaf = ElementId::make(ElementKind::Surface, e);
  return true;
}

ElementId GatherMixture::leafAt(uint32_t triangle, float b1, float b2, bool frontFace) const {
  const ElementHierarchy& h = solution_->hierarchy;
  const uint32_t patch = h.patchOfTriangle(triangle);
  if (patch == kNoIndex || !h.patches()[patch].diffuse) return {};
  uint32_t e = h.rootOf(patch, !frontFace);
  if (e == kNoIndex) return {};
  const bool isQuad = h.patches()[patch].isQuad;
  Vec2 st = h.patchParameters(triangle, b1, b2);  // the root's local coordinates
  while (firstChild_[e] != kNoIndex) e = firstChild_[e] + uint32_t(ElementHierarchy::childContaining(isQuad, st));
  return ElementId::make(ElementKind::Surface, e);
}

ElementId GatherMixture::targetAt(uint32_t triangle, float b1, float b2, bool frontFace) const {
  const uint32_t patch = solution_->hierarchy.patchOfTriangle(triangle);
  if (patch == kNoIndex) return {};
  if (!solution_->hierarchy.patches()[patch].diffuse) return ElementId::make(ElementKind::Surface, patch);
  return leafAt(triangle, b1, b2, frontFace);
}

void GatherMixture::standInsAt(const GatherSources& sources, Vec3 position, Vec3 normal, float maxSolidAngle,
                               LinkStandIns& out) const {
  out.irradiance = Rgb(0.0f);
  out.count = 0;
  if (!(maxSolidAngle > 0) || sources.empty()) return;
  auto forEachEntry = [&](auto&& visit) {
    for (int i = 0; i < sources.count; ++i) {
      const GatherSources::Receiver& r = sources.receivers[size_t(i)];
      for (uint32_t k = 0; k < r.count; ++k) visit(entries_[r.first + k]);
    }
  };
  // Candidates: surface-element sources of the links that look small enough, outermost
  // first kept (a region inside a chosen one is already covered).
  forEachEntry([&](const MixtureEntry& candidate) {
    if (out.count >= LinkStandIns::kMaxStandIns || candidate.source.kind() != ElementKind::Surface ||
        candidate.inverseArea > 0)
      return;
    const uint32_t e = candidate.source.index();
    const Vec3 toSource = solution_->hierarchy.elementCentroid(e) - position;
    const float d2 = lengthSquared(toSource);
    if (!(solution_->hierarchy.elements()[e].area < maxSolidAngle * d2)) return;
    // Only sources facing the point and in front of it (a coarse link's share must not go to
    // a part of its source the point cannot see, such as its own wall).
    if (!(dot(normal, toSource) > 0) || !(dot(solution_->hierarchy.elementNormal(e), toSource) < 0)) return;
    const std::pair<uint32_t, uint32_t> region{candidate.regionBegin, candidate.regionEnd};
    for (int i = 0; i < out.count; ++i) {
      const auto& r = out.regions[size_t(i)];
      if (r.first <= region.first && region.second <= r.second) return;  // covered already
    }
    for (int i = 0; i < out.count;) {  // chosen regions inside this one are now covered by it
      const auto& r = out.regions[size_t(i)];
      if (region.first <= r.first && r.second <= region.second) {
        --out.count;
        out.regions[size_t(i)] = out.regions[size_t(out.count)];
        out.power[size_t(i)] = out.power[size_t(out.count)];
      } else {
        ++i;
      }
    }
    out.power[size_t(out.count)] = elementPower_[e];
    out.regions[size_t(out.count++)] = region;
  });
  // The light of the chosen regions: all of each link whose source lies inside one, and of a
  // link whose source contains one the share the sampling model gives it (the region's
  // reflected power over the source's), as the hierarchy spreads a coarse link's light.
  forEachEntry([&](const MixtureEntry& m) {
    if (m.inverseArea > 0) return;
    for (int i = 0; i < out.count; ++i) {
      const auto& r = out.regions[size_t(i)];
      if (r.first <= m.regionBegin && m.regionEnd <= r.second) {
        out.irradiance += m.irradiance;
        return;
      }
    }
    for (int i = 0; i < out.count; ++i) {
      const auto& r = out.regions[size_t(i)];
      if (m.regionBegin <= r.first && r.second <= m.regionEnd)
        out.irradiance += m.irradiance * (out.power[size_t(i)] * m.inversePower);
    }
  });
}

bool GatherMixture::inStandIn(const LinkStandIns& standIns, ElementId hitLeaf) const {
  if (standIns.count == 0 || !hitLeaf.valid() || hitLeaf.kind() != ElementKind::Surface ||
      hitLeaf.index() >= elementRegion_.size())
    return false;
  const uint32_t n = elementRegion_[hitLeaf.index()].begin;
  for (int i = 0; i < standIns.count; ++i)
    if (standIns.regions[size_t(i)].first <= n && n < standIns.regions[size_t(i)].second) return true;
  return false;
}

bool GatherMixture::reflectsLight(uint32_t triangle) const {
  const ElementHierarchy& h = solution_->hierarchy;
  const uint32_t patch = h.patchOfTriangle(triangle);
  if (patch == kNoIndex) return false;
  const uint32_t back = h.rootOf(patch, true);
  return elementPower_[patch] > 0 || (back != kNoIndex && elementPower_[back] > 0);
}

bool GatherMixture::contains(ElementId source, ElementId hitLeaf) const {
  if (!hitLeaf.valid() || hitLeaf.kind() != ElementKind::Surface || hitLeaf.index() >= elementRegion_.size())
    return false;
  const uint32_t n = elementRegion_[hitLeaf.index()].begin;
  const Region r = regionOf(source);
  return r.begin <= n && n < r.end;
}

float GatherMixture::areaDensityAt(const GatherSources& sources, ElementId hitLeaf) const {
  if (sources.empty() || !hitLeaf.valid() || hitLeaf.kind() != ElementKind::Surface ||
      hitLeaf.index() >= elementPower_.size())
    return 0.0f;
  // Power-sampled sources give p_S(z) = B_r(z) / Phi_r(S); specular ones 1 / A_S.
  const float radiosity = elementPower_[hitLeaf.index()] / solution_->hierarchy.elements()[hitLeaf.index()].area;
  const uint32_t n = elementRegion_[hitLeaf.index()].begin;
  float density = 0;
  for (int i = 0; i < sources.count; ++i) {
    const GatherSources::Receiver& r = sources.receivers[size_t(i)];
    const MixtureEntry* m = entries_.data() + r.first;
    float sum = 0;
    for (uint32_t k = 0; k < r.count; ++k)
      if (m[k].regionBegin <= n && n < m[k].regionEnd)
        sum += m[k].probability * (m[k].inversePower * radiosity + m[k].inverseArea);
    density += r.probability * sum;
  }
  return density;
}

float GatherMixture::linkPdf(const GatherSources& sources, ElementId hitLeaf, float distance, float absCosHit) const {
  const float density = areaDensityAt(sources, hitLeaf);
  if (density == 0.0f) return 0.0f;
  if (!(absCosHit > 0.0f)) return kInfinity;  // grazing: the sample's weight is 0
  return density * distance * distance / absCosHit;
}

size_t GatherMixture::bytesUsed() const {
  return entries_.capacity() * sizeof(MixtureEntry) +
         (elementRegion_.capacity() + clusterRegion_.capacity()) * sizeof(Region) +
         (elementPower_.capacity() + clusterShare_.capacity() + elementWeight_.capacity() + clusterWeight_.capacity()) *
             sizeof(float) +
         firstChild_.capacity() * sizeof(uint32_t) +
         clusterPowerPrefix_.capacity() * sizeof(double) +
         (elementOffset_.capacity() + clusterOffset_.capacity()) * sizeof(uint32_t) +
         (elementUp_.capacity() + clusterUp_.capacity()) * sizeof(ElementId);
}

}  // namespace twopass
