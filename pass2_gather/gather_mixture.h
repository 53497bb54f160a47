// The link mixture of pass 2 (METHOD.md section 2): at a gathering point on leaf e, the
// links arriving at e and its ancestors give each source element a probability in
// proportion to the irradiance it delivered; a gather direction is drawn with probability
// alpha from the cosine lobe, otherwise towards a point of a source chosen by those
// probabilities.
//
// Two-step link choice, no per-leaf tables: the receivers on the leaf's chain (the leaf,
// its ancestor elements, its clusters) are chosen by their total link weight (irradiance),
// then one of the chosen receiver's links by its own weight. Memory is one entry per
// usable link (the links already bound it), and the tables build in O(links).
//
// A point on the chosen source is drawn in proportion to pass 1's reflected radiosity:
// descend the source's tree (cluster -> member patch -> elements) choosing each child by
// its reflected power, then a uniform point in the leaf. The area density at a leaf z of
// source S is then B_r(z) / Phi_r(S) (reflected radiosity over the source's reflected
// power), so samples go to the lit parts of large sources rather than uniformly over them.
// Measured on the kitchen: with uniform points, link sampling raised the per-sample error
// over BSDF sampling alone. Current numbers: bench/SPEED_ACCURACY.md, "Pass2Settings::alpha".
//
// Which links count (decided here, see linkWeight):
//  - links from punctual lights are left out: all their power is direct light, which
//    next-event estimation counts;
//  - links flagged kLinkSpecular name the mirror or glass patch the light last left (pass 1
//    records it so): they count with all their power (next-event estimation cannot reach
//    light through a mirror), and a point on that patch is drawn uniformly (it holds no
//    radiosity to sample by). The gather ray then reflects or refracts on as the path does,
//    so caustics on diffuse surfaces are aimed at instead of found by chance;
//  - a source that both emits and reflects carries emitted and reflected power in one link;
//    only the reflected share counts. A pure emitter (albedo 0) thus gets probability 0.
// These choices only shape the sampling density; the estimator divides by the exact
// mixture pdf, so none of them biases the result.
//
// The pdf of a direction (solid angle), with z the FIRST surface the ray hits:
//   alpha * p_cos + (1 - alpha) * sum_R P_R sum_{S in R, S contains z} P_{R,S} p_S(z) d^2 / |cos_z|.
// This is the pdf in the measure of first-hit points: a link sample whose point y is
// hidden behind another surface is a sample of a hidden point with zero contribution (the
// tracer rejects it), not a sample of the occluder. So the directions' pdf integrates to
// alpha + (1 - alpha) * (share of link samples whose point is visible).
//
// "S contains z" is an interval test: every surface leaf gets a number in a depth-first
// order over clusters, patches and element trees, and every element or cluster the
// interval of the leaves below it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "core/math.h"
#include "pass1_solution/pass1_solution.h"
#include "pass2_gather/mixture_learning.h"
#include "pass2_gather/volume_mixture.h"

namespace twopass {

// One usable link at one receiver.
struct MixtureEntry {
  ElementId source;        // surface element or cluster
  uint32_t regionBegin = 0;  // leaves of the source: numbers in [regionBegin, regionEnd)
  uint32_t regionEnd = 0;
  float probability = 0;     // P_{R,S}, over the entries of one receiver (sums to 1)
  float cdf = 0;             // cumulative probability up to and including this entry
  float inversePower = 0;    // 1 / Phi_r(S), reflected power of the source (luminance, W)
  float inverseArea = 0;     // mirror / glass sources only: points are uniform, density 1 / A_S
  Rgb irradiance{0.0f};      // reflected irradiance the source delivers to the receiver, W/m^2
};

// The mixture at one gathering point: the receivers of its chain that hold entries.
// Filled by GatherMixture::sourcesAt at every gathering point: the receivers carry no
// default initializers so that a GatherSources on the stack is not zeroed every sample.
struct GatherSources {
  static constexpr int kMaxReceivers = 96;
  struct Receiver {
    uint32_t first, count;  // entries in GatherMixture
    float probability;      // P_R
    float cdf;
    uint32_t specularFirst, specularCount;  // its mirror and glass sources (specularOf)
  };
  std::array<Receiver, kMaxReceivers> receivers;
  int count = 0;
  // The BSDF share learned for the chain's head (mixture_learning.h).
  float adaptiveShare = 1.0f;
  bool empty() const { return count == 0; }
};

// Links of one leaf that stand in for part of its irradiance without rays (final mode,
// Pass2Settings::linkStandInSolidAngle): their reflected irradiance, and the regions of
// their sources, which gather rays then give zero weight so nothing is counted twice.
struct LinkStandIns {
  static constexpr int kMaxStandIns = 32;
  struct Region {
    uint32_t first, second;  // leaf-number interval [first, second); not zeroed per sample
  };
  Rgb irradiance{0.0f};  // W/m^2 at the receiving leaf
  int count = 0;
  std::array<Region, kMaxStandIns> regions;
  std::array<float, kMaxStandIns> power;  // reflected power of each region's source
};

class GatherMixture {
 public:
  // Builds the per-receiver tables, the leaf numbering and the power sums; deterministic.
  explicit GatherMixture(const Pass1Solution& solution);

  const Pass1Solution& solution() const { return *solution_; }

  // The mixture at a leaf (invalid leaf: empty, the gather samples the cosine lobe only).
  void sourcesAt(ElementId leaf, GatherSources& out) const;

  // The entries of one receiver (element or cluster), sorted by region (regionBegin, then
  // outer regions first).
  std::span<const MixtureEntry> entriesOf(ElementId receiver) const;
  std::span<const MixtureEntry> entriesOf(const GatherSources::Receiver& receiver) const {
    return {entries_.data() + receiver.first, receiver.count};
  }
  // A receiver's entries whose source is a mirror or glass patch, compact (the mirror light
  // reads them at every gathering point).
  struct SpecularEntry {
    uint32_t patch;     // the source's patch
    float probability;  // P_{R,S}
  };
  std::span<const SpecularEntry> specularOf(const GatherSources::Receiver& receiver) const {
    return {specular_.data() + receiver.specularFirst, receiver.specularCount};
  }
  // Every receiver's specular entries in one array (a receiver's are at specularFirst).
  std::span<const SpecularEntry> specularEntries() const { return specular_; }

  // The BSDF share of the mixture actually used: 1 without links, else the share sourcesAt
  // chose from the links' statistics (adaptive, Pass2Settings::adaptiveShare) or alpha.
  static float bsdfShare(const GatherSources& sources, float alpha, bool adaptive) {
    return sources.empty() ? 1.0f : adaptive ? sources.adaptiveShare : alpha;
  }

  // Pass 1's values at an element as pass 2 reads them, from one compact record (see
  // ElementRecord). Invalid or non-surface ids read as off any diffuse patch, black, area 0.
  bool onDiffusePatch(ElementId e) const { return recordOf(e).diffuse != 0; }
  Rgb radiosityOf(ElementId e) const { return recordOf(e).radiosity; }
  // B_r: zero off diffuse patches and where pass 1's value is not finite.
  Rgb reflectedRadiosityOf(ElementId e) const { return recordOf(e).reflected; }
  float areaOf(ElementId e) const { return recordOf(e).area; }
  // Starts loading an element's record (no effect on results).
  void prefetch(ElementId e) const {
    if (e.valid() && e.kind() == ElementKind::Surface && e.index() < elementRecords_.size())
      __builtin_prefetch(&elementRecords_[e.index()]);
  }
  // Starts loading what sourcesAt and the link pdf read next at a leaf whose record is at
  // hand: the next receiver up its chain, and the first entries of the leaf's own.
  void prefetchChain(ElementId leaf) const;

  // The entry chosen by u in [0, 1) (receiver by P_R, then entry by P_{R,S}).
  const MixtureEntry& pick(const GatherSources& sources, float u) const { return entries_[pickIndex(sources, u)]; }
  // The same entry's source, read from the compact copy the search just went through (the
  // tracer needs only the source: a 44-byte entry would be one more cache miss per sample).
  ElementId pickSource(const GatherSources& sources, float u) const { return choices_[pickIndex(sources, u)].source; }

  // A point of `source` drawn by reflected power: uChoice picks the member patch and the
  // children down to a leaf, uPoint the point in the leaf; `leaf` is that leaf (the patch root
  // for mirror and glass). Returns false when the source has no reflected power.
  // The sample counts only if a ray towards the point first hits that same leaf: a
  // different surface just in front (a picture on a wall, a desk on the floor, both in one
  // cluster) would otherwise be taken for it at the density of the wrong leaf.
  bool samplePoint(ElementId source, float uChoice, Vec2 uPoint, Vec3* point, ElementId* leaf) const;

  // Sum over receivers and their sources containing `hitLeaf` of P_R P_{R,S} p_S(hit): the
  // link pdf in area measure at the hit.
  float areaDensityAt(const GatherSources& sources, ElementId hitLeaf) const;

  // Solid-angle link pdf for a first hit at `hitLeaf`, `distance` away, |cos| at the hit.
  float linkPdf(const GatherSources& sources, ElementId hitLeaf, float distance, float absCosHit) const;

  // Pass1Solution::leafAt through a compact copy of the element trees' child links (an 8-byte
  // TreeNode per element instead of a 44-byte SurfaceElement per level): the same leaf.
  // `leafSt`, if given, receives the point's local coordinates in that leaf (the descent
  // computes them anyway), which smoothReflectedAt reads.
  ElementId leafAt(uint32_t triangle, float b1, float b2, bool frontFace, Vec2* leafSt = nullptr) const;

  // What a gather ray's first hit is for the pdf: the leaf on a diffuse surface, the patch's
  // root element on mirror and glass (specular link sources); invalid on a miss.
  ElementId targetAt(uint32_t triangle, float b1, float b2, bool frontFace, Vec2* leafSt = nullptr) const;

  // Whether any point of the triangle's patch (either side) holds reflected light, i.e. can
  // be a link sample of a power-sampled source. False for pure emitters such as a window.
  bool reflectsLight(uint32_t triangle) const;

  // Sources of the gathering point's links that stand in for their light: surface elements
  // holding reflected light that look smaller than `maxSolidAngle` (area over the squared
  // distance of the centroid) from `position`. Their light: every link whose source lies
  // inside one, plus, of a link whose source contains one, the region's share of the
  // source's reflected power (how the sampling model spreads a coarse source's light).
  // `normal` faces the side being gathered.
  void standInsAt(const GatherSources& sources, Vec3 position, Vec3 normal, float maxSolidAngle,
                  LinkStandIns& out) const;
  bool inStandIn(const LinkStandIns& standIns, ElementId hitLeaf) const;

  // Irradiance (W/m^2, RGB) at a gathering point from its kLinkCaustic links: emitted light
  // along mirror and glass chains that only gather rays find (pass1_solution/specular_chain.h).
  // Pass2Settings::causticStandIn adds it at the first gathering point instead of that light.
  Rgb causticIrradianceAt(const GatherSources& sources) const;
  // Luminance of pass 1's irradiance at an element (all light, direct and caustic included).
  float irradianceOf(ElementId e) const { return recordOf(e).irradiance; }
  bool hasCausticLinks() const { return !causticAtFirst_.empty(); }

  // Whether `hitLeaf` lies in the region of `source` (its subtree, side included).
  bool contains(ElementId source, ElementId hitLeaf) const;

  // The weight a link gets before normalization (0: left out): luminance of its power
  // times the reflected share of its source, over the receiver's area.
  float linkWeight(const Link& link, ElementId receiver) const;
  // That share alone, whatever the receiver (0: the source is no gather source): 1 for a
  // mirror / glass link, the reflected share of a surface or cluster source, 0 otherwise.
  float linkSourceShare(const Link& link) const;
  // A mirror or glass patch as a link source (its points are drawn uniformly).
  bool isSpecularSource(ElementId source) const;
  // The "S contains z" test's numbers: a source's leaf interval [first, second) and a leaf's own.
  std::pair<uint32_t, uint32_t> leafRangeOf(ElementId source) const {
    const Region r = regionOf(source);
    return {r.begin, r.end};
  }
  uint32_t leafNumberOf(ElementId leaf) const { return recordOf(leaf).leafNumber; }

  // Points in media (volume_mixture.h): the chain of a volume leaf, directions of the mixture
  // of phase function and links there, and their exact pdf. Empty without volume elements.
  const VolumeMixture& volumeMixture() const { return volumes_; }
  VolumeMixture& mutableVolumeMixture() { return volumes_; }  // for volume_learning.h
  ElementId volumeLeafAt(MediumIndex medium, Vec3 point) const { return volumes_.leafAt(medium, point); }
  void volumeSourcesAt(ElementId volumeLeaf, VolumeSources& out) const { volumes_.sourcesAt(volumeLeaf, out); }
  // The phase function's share at such a point: 1 without links, else the learned one
  // (volume_learning.h, measured only) or Pass2Settings::mediumPhaseShare.
  static float phaseShare(const VolumeSources& sources, float mediumPhaseShare, bool adaptive) {
    return VolumeMixture::phaseShare(sources, mediumPhaseShare, adaptive);
  }
  bool sampleVolumeDirection(const VolumeSources& sources, const Medium& medium, Vec3 x, Vec3 wo, float share,
                             float uTechnique, float uChoice, Vec2 uDirection, MediumDirectionSample* out) const {
    return volumes_.sampleDirection(*this, sources, medium, x, wo, share, uTechnique, uChoice, uDirection, out);
  }
  float volumeLinkPdf(const VolumeSources& sources, Vec3 x, Vec3 direction, ElementId hitTarget, float hitDistance,
                      float absCosHit) const {
    return volumes_.linkPdf(*this, sources, x, direction, hitTarget, hitDistance, absCosHit);
  }
  float volumeDirectionPdf(const VolumeSources& sources, const Medium& medium, Vec3 x, Vec3 wo, Vec3 wi, float share,
                           ElementId hitTarget, float hitDistance, float absCosHit) const {
    return volumes_.directionPdf(*this, sources, medium, x, wo, wi, share, hitTarget, hitDistance, absCosHit);
  }
  // The irradiance (W/m^2, RGB) a usable link delivers: its power times the reflected share
  // (1 for specular links) over the receiver's area.
  Rgb linkIrradiance(const Link& link, ElementId receiver) const;

  // Reflected power (luminance, W) of an element's subtree or a cluster's members.
  double reflectedPower(ElementId id) const;

  // Corner values of the solution for a smooth (interpolated) first-pass radiosity at gather
  // hits (Pass2Settings::smoothGather); null until built.
  // The reflected radiosity in them is scaled per patch side so that smooth reads keep that
  // side's energy (the area integral of the flat values over that of the interpolation, which
  // averages each leaf's corners, not its value). Unscaled, the interpolation averaged lower
  // on the kitchen (final's bias -0.23% smooth, -0.07% flat); a factor per leaf would bring
  // back the leaves' noise that smooth reads remove.
  void buildCornerValues();
  const CornerValues* cornerValues() const { return corners_.empty() ? nullptr : &corners_; }
  // The smooth B_r at local coordinates `leafSt` of a leaf (from leafAt): the value
  // Pass1Solution::smoothReflectedRadiosity gives with cornerValues(), read from the leaf's
  // record, which the gather has just fetched, instead of three more arrays. Flat where the
  // leaf has no corner slots (or before buildCornerValues).
  Rgb smoothReflectedAt(ElementId leaf, Vec2 leafSt) const {
    const ElementRecord& r = recordOf(leaf);
    if (r.cornerOffset == kNoIndex) return r.reflected;
    return interpolateCorners(&corners_.radiosity[r.cornerOffset], r.quad != 0, leafSt);
  }
  // The receivers that start some leaf's chain (sourcesAt begins there), each with the
  // diffuse leaves whose chain it starts: all of them get the same mixture and share.
  struct ChainHeads {
    std::vector<ElementId> heads;
    std::vector<uint32_t> firstLeaf;  // heads.size() + 1 offsets into leaves
    std::vector<uint32_t> leaves;     // element indices, ascending per head
  };
  ChainHeads chainHeads() const;
  // The BSDF share, as a level of MixtureLearning, that the points whose chain starts at
  // `head` take with Pass2Settings::adaptiveShare (mixture_learning.h learns it).
  void setShareLevel(ElementId head, uint32_t level);
  uint32_t shareLevelOf(ElementId head) const { return receiverOf(head).shareLevel; }
  // The next receiver up a chain (invalid at its end).
  ElementId chainNext(ElementId receiver) const { return receiverOf(receiver).up; }

  size_t entryCount() const { return entries_.size(); }
  size_t bytesUsed() const;

 private:
  // Reflected shares below this are float rounding of B - E (a float holds ~7 digits).
  static constexpr float kNegligibleShare = 1e-5f;
  struct Region {
    uint32_t begin = 0, end = 0;
  };
  // A receiver's entries, its BSDF share and the next receiver up its chain, in 24 bytes.
  struct ReceiverRecord {
    ElementId up;        // nearest strict ancestor holding entries
    float weight = 0;    // total link weight; 0: no entries
    uint32_t first = 0;  // into entries_
    uint32_t count : 24 = 0;      // kMaxEntriesPerReceiver bounds it
    uint32_t shareLevel : 8 = 0;  // as a head: its learned share (mixture_learning.h)
    uint32_t specularFirst = 0;  // into specular_
    uint32_t specularCount = 0;
  };
  // A receiver's usable links as entries (no solution comes near: pass 1 keeps 24 by default).
  static constexpr uint32_t kMaxEntriesPerReceiver = (1u << 24) - 1;
  static_assert(sizeof(ReceiverRecord) == 24);
  // What a gather vertex reads of an element, in one cache line: the hit's leaf is read for
  // the link pdf, the roulette and then as the next gathering point. Its first read is a
  // cache miss either way; from five arrays and the 44-byte SurfaceElement the other reads
  // were misses too. With the compact tables below, guided on the kitchen is ~7% faster.
  struct alignas(64) ElementRecord {
    Rgb radiosity{0.0f};           // B, emission included
    Rgb reflected{0.0f};           // B_r; zero off diffuse patches and where not finite
    uint32_t leafNumber : 30 = 0;  // the element's first leaf number (its own, for a leaf)
    uint32_t diffuse : 1 = 0;      // on a diffuse patch (not mirror or glass)
    uint32_t quad : 1 = 0;         // its patch is a quad (corner interpolation)
    float area = 0;
    ReceiverRecord receiver;       // its own entries and the next receiver up
    uint32_t cornerOffset = kNoIndex;  // a leaf's first slot in corners_, kNoIndex without
    float irradiance = 0;              // luminance of pass 1's irradiance E (W/m^2)
  };
  static_assert(sizeof(ElementRecord) == 64);
  // What areaDensityAt reads of an entry (16 bytes of its 44): it scans every entry of the
  // chain (46 on average on the kitchen) for the few whose region holds the hit.
  struct EntryBounds {
    uint32_t begin, end;  // the source's leaf numbers
    float powerDensity;   // P_{R,S} / Phi_r(S): times B_r(z), the area density at z
    float areaDensity;    // P_{R,S} / A_S for mirror and glass sources, else 0
  };
  const ElementRecord& recordOf(ElementId e) const {
    static constexpr ElementRecord kNone{};
    return e.valid() && e.kind() == ElementKind::Surface && e.index() < elementRecords_.size()
               ? elementRecords_[e.index()]
               : kNone;
  }
  const ReceiverRecord& receiverOf(ElementId id) const {
    return id.kind() == ElementKind::Surface ? elementRecords_[id.index()].receiver : clusterReceivers_[id.index()];
  }
  ReceiverRecord& receiverOf(ElementId id) {
    return id.kind() == ElementKind::Surface ? elementRecords_[id.index()].receiver : clusterReceivers_[id.index()];
  }
  Region regionOf(ElementId id) const;
  float reflectedShare(ElementId source) const;
  void numberLeaves();
  void sumPowers();
  void buildEntries();
  void linkReceivers();
  void buildRecords();

  const Pass1Solution* solution_;
  // Per element, what the descents read: leafAt by position, samplePoint by power. Four
  // siblings' nodes share one cache line, so a level costs one miss.
  struct TreeNode {
    uint32_t firstChild = kNoIndex;  // SurfaceElement::firstChild
    float power = 0;                 // reflected power of the subtree (luminance, W)
  };
  std::vector<TreeNode> nodes_;
  std::vector<Region> elementRegion_, clusterRegion_;
  std::vector<double> clusterPowerPrefix_;   // over clusterPatchOrder: front-root powers
  std::vector<float> clusterShare_;          // reflected / total radiosity per cluster
  std::vector<ReceiverRecord> clusterReceivers_;
  std::vector<ElementRecord> elementRecords_;
  std::vector<MixtureEntry> entries_;
  std::vector<EntryBounds> bounds_;  // per entry, as entries_
  // Per entry, what pick reads: MixtureEntry::cdf and the source, 8 bytes.
  struct EntryChoice {
    float cdf;
    ElementId source;
  };
  static_assert(sizeof(EntryChoice) == 8);
  std::vector<EntryChoice> choices_;
  uint32_t pickIndex(const GatherSources& sources, float u) const;
  std::vector<SpecularEntry> specular_;
  // At each receiver's first entry, the irradiance of its kLinkCaustic links (0 at the other
  // entries); empty when there are none.
  std::vector<Rgb> causticAtFirst_;
  CornerValues corners_;
  VolumeMixture volumes_;  // built last: it reads the surface tables
};

}  // namespace twopass
