#include "pass2_gather/volume_mixture.h"

#include <algorithm>
#include <cmath>

#include "pass2_gather/gather_mixture.h"

namespace twopass {

VolumeMixture::VolumeMixture(const Pass1Solution& solution, const GatherMixture& surfaces) : solution_(&solution) {
  buildEntries(surfaces);
  linkReceivers();
}

void VolumeMixture::buildEntries(const GatherMixture& surfaces) {
  const std::vector<VolumeElement>& volumes = solution_->volumes.elements();
  const std::vector<Link>& links = solution_->links.all();
  // Links are sorted by (receiver, source, flags): volume receivers (kind 2) come after every
  // surface element and cluster, one run each.
  const auto firstVolumeLink = std::partition_point(links.begin(), links.end(), [](const Link& l) {
    return l.receiver.kind() == ElementKind::Surface || l.receiver.kind() == ElementKind::Cluster;
  });
  struct Candidate {
    VolumeMixtureEntry entry;
    double weight;
  };
  std::vector<Candidate> run;
  for (auto first = firstVolumeLink; first != links.end();) {
    const ElementId receiver = first->receiver;
    auto last = first;
    while (last != links.end() && last->receiver == receiver) ++last;
    const bool usable = receiver.kind() == ElementKind::Volume && receiver.index() < volumes.size() &&
                        volumes[receiver.index()].volume() > 0;
    if (!usable) {
      first = last;
      continue;
    }
    const float volume = volumes[receiver.index()].volume();
    run.clear();
    double total = 0;
    for (auto l = first; l != last; ++l) {
      float share = 0;
      if (l->source.valid() && l->source.kind() == ElementKind::Volume) {
        // Volume elements emit nothing: all they re-emit is scattered light.
        const bool known = l->source.index() < volumes.size() && volumes[l->source.index()].volume() > 0;
        share = known && !(l->flags & kLinkSpecular) ? 1.0f : 0.0f;
      } else {
        share = surfaces.linkSourceShare(*l);
      }
      const float w = luminance(l->power) * share / volume;
      if (!(w > 0) || !std::isfinite(w)) continue;
      const Rgb inScattered = l->power * (share * 0.25f * kInvPi / volume);
      if (!run.empty() && run.back().entry.source == l->source) {  // the same source, other flags
        run.back().weight += w;
        run.back().entry.inScattered += inScattered;
      } else {
        run.push_back({{l->source, 0, 0, inScattered}, double(w)});
      }
      total += w;
    }
    first = last;
    if (run.empty() || !(total > 0)) continue;
    // Surface sources first, by region as GatherMixture sorts them (the pdf stops at the first
    // region beginning after the hit's leaf number), then volume sources.
    auto isVolume = [](const Candidate& c) { return c.entry.source.kind() == ElementKind::Volume; };
    auto order = [&](const Candidate& a, const Candidate& b) {
      if (isVolume(a) != isVolume(b)) return isVolume(b);
      if (isVolume(a)) return a.entry.source.bits < b.entry.source.bits;
      const auto ra = surfaces.leafRangeOf(a.entry.source), rb = surfaces.leafRangeOf(b.entry.source);
      if (ra.first != rb.first) return ra.first < rb.first;
      if (ra.second != rb.second) return ra.second > rb.second;
      return a.entry.source.bits < b.entry.source.bits;
    };
    std::sort(run.begin(), run.end(), order);
    if (records_.empty()) records_.resize(volumes.size());
    ReceiverRecord& record = records_[receiver.index()];
    record.first = uint32_t(entries_.size());
    record.surfaceFirst = uint32_t(surfaceBounds_.size());
    record.volumeFirst = uint32_t(volumeBounds_.size());
    record.weight = float(total);
    double running = 0;
    for (const Candidate& c : run) {
      VolumeMixtureEntry e = c.entry;
      e.probability = float(c.weight / total);
      running += e.probability;
      e.cdf = float(running);
      entries_.push_back(e);
      if (isVolume(c)) {
        const VolumeElement& box = volumes[e.source.index()];
        volumeBounds_.push_back({box.lower, box.upper, e.probability / box.volume()});
        ++record.volumeCount;
      } else {
        const auto range = surfaces.leafRangeOf(e.source);
        SurfaceBounds b{range.first, range.second, 0.0f, 0.0f};
        if (surfaces.isSpecularSource(e.source)) b.areaDensity = e.probability / solution_->sourceArea(e.source);
        else b.powerDensity = float(e.probability / surfaces.reflectedPower(e.source));
        surfaceBounds_.push_back(b);
        ++record.surfaceCount;
      }
    }
    entries_.back().cdf = 1.0f;
    ++receiverCount_;
  }
  entries_.shrink_to_fit();
  surfaceBounds_.shrink_to_fit();
  volumeBounds_.shrink_to_fit();
}

// Skip pointers up the octree, as GatherMixture's up the element trees. Parents come before
// their children in the arena.
void VolumeMixture::linkReceivers() {
  if (records_.empty()) return;
  const std::vector<VolumeElement>& volumes = solution_->volumes.elements();
  for (uint32_t e = 0; e < volumes.size(); ++e) {
    const uint32_t p = volumes[e].parent;
    if (p == kNoIndex) continue;
    records_[e].up = records_[p].weight > 0 ? ElementId::make(ElementKind::Volume, p) : records_[p].up;
  }
}

ElementId VolumeMixture::leafAt(MediumIndex medium, Vec3 point) const {
  if (!solution_) return {};
  const uint32_t root = solution_->volumes.rootOf(medium);
  if (root == kNoIndex) return {};
  return ElementId::make(ElementKind::Volume, solution_->volumes.leafContaining(root, point));
}

void VolumeMixture::sourcesAt(ElementId volumeLeaf, VolumeSources& out) const {
  out.count = 0;
  out.adaptiveShare = 1.0f;
  if (!volumeLeaf.valid() || volumeLeaf.kind() != ElementKind::Volume || volumeLeaf.index() >= records_.size()) return;
  const ReceiverRecord& own = records_[volumeLeaf.index()];
  double total = 0;
  for (ElementId id = own.weight > 0 ? volumeLeaf : own.up; id.valid() && out.count < VolumeSources::kMaxReceivers;) {
    const ReceiverRecord& r = records_[id.index()];
    if (out.count == 0) out.adaptiveShare = float(r.shareLevel) / 255.0f;
    out.receivers[size_t(out.count++)] = {r.first,        r.surfaceCount, r.volumeCount, r.surfaceFirst,
                                          r.volumeFirst, r.weight,       0.0f};
    total += r.weight;
    id = r.up;
  }
  normalizeChain(out.receivers.data(), out.count, total);
}

VolumeMixture::ChainHeads VolumeMixture::chainHeads() const {
  ChainHeads out;
  if (records_.empty()) return out;
  const std::vector<VolumeElement>& volumes = solution_->volumes.elements();
  std::vector<uint32_t> headOf(volumes.size(), kNoIndex), count(volumes.size(), 0);
  for (uint32_t v = 0; v < volumes.size(); ++v) {
    if (!volumes[v].isLeaf()) continue;
    const ElementId head = records_[v].weight > 0 ? ElementId::make(ElementKind::Volume, v) : records_[v].up;
    if (!head.valid()) continue;
    headOf[v] = head.index();
    ++count[head.index()];
  }
  std::vector<uint32_t> position(volumes.size(), 0);
  for (uint32_t h = 0; h < volumes.size(); ++h) {
    if (count[h] == 0) continue;
    out.heads.push_back(ElementId::make(ElementKind::Volume, h));
    out.firstLeaf.push_back(uint32_t(out.leaves.size()));
    position[h] = uint32_t(out.leaves.size());
    out.leaves.resize(out.leaves.size() + count[h]);
  }
  out.firstLeaf.push_back(uint32_t(out.leaves.size()));
  for (uint32_t v = 0; v < volumes.size(); ++v)
    if (headOf[v] != kNoIndex) out.leaves[position[headOf[v]]++] = v;
  return out;
}

void VolumeMixture::setShareLevel(ElementId head, uint32_t level) {
  if (head.kind() == ElementKind::Volume && head.index() < records_.size())
    records_[head.index()].shareLevel = std::min(level, 255u);
}

std::span<const VolumeMixtureEntry> VolumeMixture::entriesOf(ElementId volumeReceiver) const {
  if (!volumeReceiver.valid() || volumeReceiver.kind() != ElementKind::Volume ||
      volumeReceiver.index() >= records_.size())
    return {};
  const ReceiverRecord& r = records_[volumeReceiver.index()];
  return {entries_.data() + r.first, r.surfaceCount + r.volumeCount};
}

ElementId VolumeMixture::chainNext(ElementId volumeReceiver) const {
  if (!volumeReceiver.valid() || volumeReceiver.kind() != ElementKind::Volume ||
      volumeReceiver.index() >= records_.size())
    return {};
  return records_[volumeReceiver.index()].up;
}

const VolumeMixtureEntry& VolumeMixture::pick(const VolumeSources& sources, float uPick) const {
  int i = 0;
  while (i + 1 < sources.count && !(uPick < sources.receivers[size_t(i)].cdf)) ++i;
  const VolumeSources::Receiver& r = sources.receivers[size_t(i)];
  const float below = r.cdf - r.probability;
  const float v = std::clamp((uPick - below) / r.probability, 0.0f, 1.0f);
  const VolumeMixtureEntry* begin = entries_.data() + r.first;
  const VolumeMixtureEntry* end = begin + r.surfaceCount + r.volumeCount;
  const VolumeMixtureEntry* it =
      std::upper_bound(begin, end, v, [](float value, const VolumeMixtureEntry& e) { return value < e.cdf; });
  return it == end ? *(end - 1) : *it;
}

bool VolumeMixture::sampleLink(const GatherMixture& surfaces, const VolumeSources& sources, Vec3 x, float uPick,
                               float uChoice, Vec2 uPoint, VolumeLinkSample* out) const {
  if (sources.empty()) return false;
  const VolumeMixtureEntry& entry = pick(sources, uPick);
  if (entry.source.kind() == ElementKind::Volume) {
    out->point = solution_->volumes.pointIn(entry.source.index(), {uChoice, uPoint.x, uPoint.y});
    out->surfaceTarget = {};
  } else if (!surfaces.samplePoint(entry.source, uChoice, uPoint, &out->point, &out->surfaceTarget)) {
    return false;
  }
  const Vec3 toPoint = out->point - x;
  out->distance = length(toPoint);
  if (!(out->distance > 0.0f) || !std::isfinite(out->distance)) return false;
  out->direction = toPoint / out->distance;
  return true;
}

float VolumeMixture::chordDensity(Vec3 x, Vec3 direction, Vec3 lower, Vec3 upper, float inverseVolume) {
  float t0 = 0.0f, t1 = kInfinity;
  for (int axis = 0; axis < 3; ++axis) {
    const float d = direction[axis], o = x[axis];
    if (d == 0.0f) {
      if (o < lower[axis] || o > upper[axis]) return 0.0f;  // parallel to the slab, outside it
      continue;
    }
    const float inverse = 1.0f / d;
    float near = (lower[axis] - o) * inverse, far = (upper[axis] - o) * inverse;
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  if (!(t1 > t0)) return 0.0f;
  // t1^3 - t0^3 factored: no cancellation for a thin chord far away.
  return inverseVolume * (t1 - t0) * (t1 * t1 + t1 * t0 + t0 * t0) * (1.0f / 3.0f);
}

float VolumeMixture::linkPdf(const GatherMixture& surfaces, const VolumeSources& sources, Vec3 x, Vec3 direction,
                             ElementId hitTarget, float hitDistance, float absCosHit) const {
  if (sources.empty()) return 0.0f;
  // Surface sources holding the first hit, in area measure at the hit (GatherMixture::areaDensityAt).
  float area = 0.0f;
  const bool hitSurface = hitTarget.valid() && hitTarget.kind() == ElementKind::Surface &&
                          hitTarget.index() < solution_->hierarchy.elements().size();
  const uint32_t n = hitSurface ? surfaces.leafNumberOf(hitTarget) : 0;
  const float radiosity = hitSurface ? luminance(surfaces.reflectedRadiosityOf(hitTarget)) : 0.0f;
  float chord = 0.0f;
  for (int i = 0; i < sources.count; ++i) {
    const VolumeSources::Receiver& r = sources.receivers[size_t(i)];
    if (hitSurface) {
      const SurfaceBounds* b = surfaceBounds_.data() + r.surfaceFirst;
      float sum = 0.0f;
      for (uint32_t k = 0; k < r.surfaceCount && b[k].begin <= n; ++k)  // sorted by begin
        if (n < b[k].end) sum += b[k].powerDensity * radiosity + b[k].areaDensity;
      area += r.probability * sum;
    }
    const VolumeBounds* v = volumeBounds_.data() + r.volumeFirst;
    float sum = 0.0f;
    for (uint32_t k = 0; k < r.volumeCount; ++k) sum += chordDensity(x, direction, v[k].lower, v[k].upper, v[k].density);
    chord += r.probability * sum;
  }
  float surfacePdf = 0.0f;
  if (area > 0.0f) {
    if (!(absCosHit > 0.0f)) return kInfinity;  // grazing: the sample's weight is 0
    surfacePdf = area * hitDistance * hitDistance / absCosHit;
  }
  return surfacePdf + chord;
}

bool VolumeMixture::sampleDirection(const GatherMixture& surfaces, const VolumeSources& sources, const Medium& medium,
                                    Vec3 x, Vec3 wo, float share, float uTechnique, float uChoice, Vec2 uDirection,
                                    MediumDirectionSample* out) const {
  const float s = phaseShare(sources, share);
  if (uTechnique < s) {
    float pdf = 0.0f;
    out->direction = medium.samplePhase(wo, uDirection, &pdf);
    out->fromLinks = false;
    return pdf > 0.0f;
  }
  const float u = std::clamp((uTechnique - s) / (1.0f - s), 0.0f, 1.0f);
  if (!sampleLink(surfaces, sources, x, u, uChoice, uDirection, &out->link)) return false;
  out->direction = out->link.direction;
  out->fromLinks = true;
  return true;
}

float VolumeMixture::directionPdf(const GatherMixture& surfaces, const VolumeSources& sources, const Medium& medium,
                                  Vec3 x, Vec3 wo, Vec3 wi, float share, ElementId hitTarget, float hitDistance,
                                  float absCosHit) const {
  const float s = phaseShare(sources, share);
  const float phase = medium.phase(wo, wi);
  if (s >= 1.0f) return phase;
  return s * phase + (1.0f - s) * linkPdf(surfaces, sources, x, wi, hitTarget, hitDistance, absCosHit);
}

size_t VolumeMixture::bytesUsed() const {
  return records_.capacity() * sizeof(ReceiverRecord) + entries_.capacity() * sizeof(VolumeMixtureEntry) +
         surfaceBounds_.capacity() * sizeof(SurfaceBounds) + volumeBounds_.capacity() * sizeof(VolumeBounds);
}

}  // namespace twopass
