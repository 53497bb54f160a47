#include "pass2_gather/gather_mixture.h"

#include <algorithm>
#include <cmath>


namespace twopass {

GatherMixture::Region GatherMixture::regionOf(ElementId id) const {
  if (!id.valid()) return {};
  if (id.kind() == ElementKind::Surface && id.index() < elementRegion_.size()) return elementRegion_[id.index()];
  if (id.kind() == ElementKind::Cluster && id.index() < clusterRegion_.size()) return clusterRegion_[id.index()];
  return {};
}

double GatherMixture::reflectedPower(ElementId id) const {
  if (!id.valid()) return 0;
  if (id.kind() == ElementKind::Surface && id.index() < nodes_.size()) return nodes_[id.index()].power;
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

float GatherMixture::linkSourceShare(const Link& link) const {
  if (!link.source.valid()) return 0.0f;
  const ElementKind kind = link.source.kind();
  if (kind != ElementKind::Surface && kind != ElementKind::Cluster) return 0.0f;
  const bool specular = (link.flags & kLinkSpecular) != 0;
  // A specular link names the mirror or glass it came through (older solutions named the
  // emitter: such links are left out, as they were then).
  if (specular != isSpecularSource(link.source)) return 0.0f;
  if (!specular && !(reflectedPower(link.source) > 0)) return 0.0f;  // nothing to aim at
  if (!(solution_->sourceArea(link.source) > 0)) return 0.0f;
  return specular ? 1.0f : reflectedShare(link.source);
}

float GatherMixture::linkWeight(const Link& link, ElementId receiver) const {
  const float share = linkSourceShare(link);
  if (!(share > 0)) return 0.0f;
  const float receiverArea = solution_->sourceArea(receiver);
  if (!(receiverArea > 0)) return 0.0f;
  const float w = luminance(link.power) * share / receiverArea;
  return w > 0 && std::isfinite(w) ? w : 0.0f;
}

Rgb GatherMixture::linkIrradiance(const Link& link, ElementId receiver) const {
  const bool specular = (link.flags & kLinkSpecular) != 0;
  return link.power * ((specular ? 1.0f : reflectedShare(link.source)) / solution_->sourceArea(receiver));
}

std::span<const MixtureEntry> GatherMixture::entriesOf(ElementId receiver) const {
  if (!receiver.valid()) return {};
  const bool known = (receiver.kind() == ElementKind::Surface && receiver.index() < elementRecords_.size()) ||
                     (receiver.kind() == ElementKind::Cluster && receiver.index() < clusterReceivers_.size());
  if (!known) return {};
  const ReceiverRecord& r = receiverOf(receiver);
  return {entries_.data() + r.first, r.count};
}

void GatherMixture::sourcesAt(ElementId leaf, GatherSources& out) const {
  out.count = 0;
  out.adaptiveShare = 1.0f;
  if (!leaf.valid() || leaf.kind() != ElementKind::Surface || leaf.index() >= elementRecords_.size()) return;
  double total = 0;
  // The skip pointers already stop back sides at their root (clusters hold front sides only).
  const ReceiverRecord& own = elementRecords_[leaf.index()].receiver;
  for (ElementId id = own.weight > 0 ? leaf : own.up; id.valid() && out.count < GatherSources::kMaxReceivers;) {
    const ReceiverRecord& record = receiverOf(id);
    // The chain head's share: every leaf of one head has this same mixture.
    if (out.count == 0) out.adaptiveShare = MixtureLearning::shareOfLevel(record.shareLevel);
    out.receivers[size_t(out.count++)] = {record.first,        record.count,         record.weight, 0.0f,
                                          record.specularFirst, record.specularCount};
    total += record.weight;
    id = record.up;
  }
  normalizeChain(out.receivers.data(), out.count, total);
}

GatherMixture::ChainHeads GatherMixture::chainHeads() const {
  const std::vector<SurfaceElement>& elements = solution_->hierarchy.elements();
  const std::vector<Patch>& patches = solution_->hierarchy.patches();
  // Per leaf its head, then a counting sort by head (element heads first, then clusters).
  const size_t elementCount = elements.size();
  auto slotOf = [&](ElementId id) { return id.kind() == ElementKind::Surface ? id.index() : elementCount + id.index(); };
  std::vector<uint32_t> count(elementCount + clusterReceivers_.size() + 1, 0);
  std::vector<uint32_t> headOf(elementCount, kNoIndex);
  for (uint32_t e = 0; e < elementCount; ++e) {
    if (!elements[e].isLeaf() || !patches[elements[e].patch].diffuse) continue;
    const ReceiverRecord& own = elementRecords_[e].receiver;
    const ElementId head = own.weight > 0 ? ElementId::make(ElementKind::Surface, e) : own.up;
    if (!head.valid()) continue;
    headOf[e] = uint32_t(slotOf(head));
    ++count[headOf[e]];
  }
  ChainHeads out;
  std::vector<uint32_t> position(count.size(), 0);
  for (size_t slot = 0; slot + 1 < count.size(); ++slot) {
    if (count[slot] == 0) continue;
    out.heads.push_back(slot < elementCount ? ElementId::make(ElementKind::Surface, uint32_t(slot))
                                            : ElementId::make(ElementKind::Cluster, uint32_t(slot - elementCount)));
    out.firstLeaf.push_back(uint32_t(out.leaves.size()));
    position[slot] = uint32_t(out.leaves.size());
    out.leaves.resize(out.leaves.size() + count[slot]);
  }
  out.firstLeaf.push_back(uint32_t(out.leaves.size()));
  for (uint32_t e = 0; e < elementCount; ++e)
    if (headOf[e] != kNoIndex) out.leaves[position[headOf[e]]++] = e;
  return out;
}

void GatherMixture::setShareLevel(ElementId head, uint32_t level) {
  receiverOf(head).shareLevel = std::min(level, MixtureLearning::kShareLevels) & 0xffu;
}

void GatherMixture::prefetchChain(ElementId leaf) const {
  if (!leaf.valid() || leaf.kind() != ElementKind::Surface || leaf.index() >= elementRecords_.size()) return;
  const ReceiverRecord& own = elementRecords_[leaf.index()].receiver;
  if (own.up.valid()) __builtin_prefetch(&receiverOf(own.up));
  if (own.count > 0) {
    __builtin_prefetch(&bounds_[own.first]);
    __builtin_prefetch(&choices_[own.first]);
  }
}

uint32_t GatherMixture::pickIndex(const GatherSources& sources, float u) const {
  int r = 0;
  while (r + 1 < sources.count && !(u < sources.receivers[size_t(r)].cdf)) ++r;
  const GatherSources::Receiver& receiver = sources.receivers[size_t(r)];
  const float below = receiver.cdf - receiver.probability;
  const float v = std::clamp((u - below) / receiver.probability, 0.0f, 1.0f);
  const EntryChoice* begin = choices_.data() + receiver.first;
  const EntryChoice* end = begin + receiver.count;
  const EntryChoice* it =
      std::upper_bound(begin, end, v, [](float value, const EntryChoice& choice) { return value < choice.cdf; });
  return receiver.first + uint32_t((it == end ? end - 1 : it) - begin);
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
    // Mirror and glass patches hold no reflected power: checked only then, so that a diffuse
    // source's descent does not wait for its element and patch records first.
    if (!(nodes_[e].power > 0) && isSpecularSource(source)) {  // uniform on the mirror / glass patch
      Vec2 st = uPoint;
      if (!h.patches()[h.elements()[e].patch].isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
      *point = h.elementPoint(e, st);
      *leaf = source;
      return true;
    }
  } else {
    return false;
  }
  if (!(nodes_[e].power > 0)) return false;
  while (nodes_[e].firstChild != kNoIndex) {
    const uint32_t child = nodes_[e].firstChild;
    float total = 0;
    for (uint32_t k = 0; k < 4; ++k) total += nodes_[child + k].power;
    const double target = u * double(total);
    double below = 0;
    uint32_t k = 0;
    // The last child with power takes what rounding leaves over.
    uint32_t lastWithPower = 0;
    for (uint32_t j = 0; j < 4; ++j)
      if (nodes_[child + j].power > 0) lastWithPower = j;
    for (; k < lastWithPower; ++k) {
      const double p = nodes_[child + k].power;
      if (p > 0 && target < below + p) break;
      below += p;
    }
    const double p = nodes_[child + k].power;
    u = std::clamp((target - below) / p, 0.0, 1.0);
    e = child + k;
  }
  Vec2 st = uPoint;
  if (!h.patches()[h.elements()[e].patch].isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
  *point = h.elementPoint(e, st);
  *leaf = ElementId::make(ElementKind::Surface, e);
  return true;
}

ElementId GatherMixture::leafAt(uint32_t triangle, float b1, float b2, bool frontFace, Vec2* leafSt) const {
  const ElementHierarchy& h = solution_->hierarchy;
  const uint32_t patch = h.patchOfTriangle(triangle);
  if (patch == kNoIndex || !h.patches()[patch].diffuse) return {};
  uint32_t e = h.rootOf(patch, !frontFace);
  if (e == kNoIndex) return {};
  const bool isQuad = h.patches()[patch].isQuad;
  Vec2 st = h.patchParameters(triangle, b1, b2);  // the root's local coordinates
  while (nodes_[e].firstChild != kNoIndex)
    e = nodes_[e].firstChild + uint32_t(ElementHierarchy::childContaining(isQuad, st));
  if (leafSt) *leafSt = st;
  return ElementId::make(ElementKind::Surface, e);
}

ElementId GatherMixture::targetAt(uint32_t triangle, float b1, float b2, bool frontFace, Vec2* leafSt) const {
  const uint32_t patch = solution_->hierarchy.patchOfTriangle(triangle);
  if (patch == kNoIndex) return {};
  if (!solution_->hierarchy.patches()[patch].diffuse) return ElementId::make(ElementKind::Surface, patch);
  return leafAt(triangle, b1, b2, frontFace, leafSt);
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
    const LinkStandIns::Region region{candidate.regionBegin, candidate.regionEnd};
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
    out.power[size_t(out.count)] = nodes_[e].power;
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
      hitLeaf.index() >= elementRecords_.size())
    return false;
  const uint32_t n = elementRecords_[hitLeaf.index()].leafNumber;  // the record the pdf just read
  for (int i = 0; i < standIns.count; ++i)
    if (standIns.regions[size_t(i)].first <= n && n < standIns.regions[size_t(i)].second) return true;
  return false;
}

Rgb GatherMixture::causticIrradianceAt(const GatherSources& sources) const {
  Rgb sum(0.0f);
  if (causticAtFirst_.empty()) return sum;
  for (int r = 0; r < sources.count; ++r) sum += causticAtFirst_[sources.receivers[size_t(r)].first];
  return sum;
}

bool GatherMixture::reflectsLight(uint32_t triangle) const {
  const ElementHierarchy& h = solution_->hierarchy;
  const uint32_t patch = h.patchOfTriangle(triangle);
  if (patch == kNoIndex) return false;
  const uint32_t back = h.rootOf(patch, true);
  return nodes_[patch].power > 0 || (back != kNoIndex && nodes_[back].power > 0);
}

bool GatherMixture::contains(ElementId source, ElementId hitLeaf) const {
  if (!hitLeaf.valid() || hitLeaf.kind() != ElementKind::Surface || hitLeaf.index() >= elementRecords_.size())
    return false;
  const uint32_t n = elementRecords_[hitLeaf.index()].leafNumber;
  const Region r = regionOf(source);
  return r.begin <= n && n < r.end;
}

float GatherMixture::areaDensityAt(const GatherSources& sources, ElementId hitLeaf) const {
  if (sources.empty() || !hitLeaf.valid() || hitLeaf.kind() != ElementKind::Surface ||
      hitLeaf.index() >= elementRecords_.size())
    return 0.0f;
  // Power-sampled sources give p_S(z) = B_r(z) / Phi_r(S); specular ones 1 / A_S.
  const ElementRecord& hit = elementRecords_[hitLeaf.index()];
  const float radiosity = luminance(hit.reflected);
  const uint32_t n = hit.leafNumber;
  float density = 0;
  for (int i = 0; i < sources.count; ++i) {
    const GatherSources::Receiver& r = sources.receivers[size_t(i)];
    const EntryBounds* b = bounds_.data() + r.first;
    float sum = 0;
    for (uint32_t k = 0; k < r.count && b[k].begin <= n; ++k)  // sorted by begin
      if (n < b[k].end) sum += b[k].powerDensity * radiosity + b[k].areaDensity;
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

}  // namespace twopass
