#include "pass1_hmcr/pass1_solver.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/rng.h"
#include "pass1_hmcr/active_sets.h"
#include "pass1_hmcr/deposit_mix.h"
#include "pass1_hmcr/incremental_plan.h"
#include "pass1_hmcr/memory_budget.h"
#include "pass1_hmcr/occluder_split.h"
#include "pass1_hmcr/particle_tracer.h"
#include "pass1_hmcr/pass1_progress.h"
#include "pass1_hmcr/volume_state.h"
#include "pass1_solution/specular_chain.h"
#include "pass1_solution/volume_march.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

enum class Phase { Incremental, Regular };


// Everything one solve keeps between iterations, besides the solution itself.
class Solver {
 public:
  Solver(const RenderScene& scene, const Pass1Settings& settings, Pass1Solution& solution)
      : scene_(scene), settings_(settings), sol_(solution), lights_(scene), volumes_(scene) {}

  void run(const ProgressCallback& progress, const CancelToken* cancel, const Pass1IterationCallback& onIteration);

 private:
  Rgb emissionOf(uint32_t element) const {
    const SurfaceElement& e = sol_.hierarchy.elements()[element];
    const Patch& p = sol_.hierarchy.patches()[e.patch];
    return e.backSide ? p.backExitance : p.frontExitance;
  }
  void growState();  // keeps the per-element arrays as long as the element arena
  uint32_t subdivide(uint32_t element);
  bool maySplit(uint32_t leaf);  // whether its four children fit the memory budget (notes refusals)
  bool descendsPastOccluder(uint32_t element);  // tests the element on first use
  void applyRecords(const std::vector<ParticleRecord>& records, std::vector<LinkDeposit>& deposits);
  void pushPull(Phase phase, double regularWeight, double newWeight);
  uint64_t pushPullElement(uint32_t e, Rgb fromCluster, Phase phase, float keep, float fresh, double totals[4],
                           uint8_t& activity);
  void rescanActivity();  // every patch's activity flags and source marks from scratch

  const RenderScene& scene_;
  const Pass1Settings& settings_;
  Pass1Solution& sol_;
  LightSampler lights_;
  VolumeState volumes_;  // media and volume elements (volume_state.h); empty without media
  std::vector<Rgb> unshot_;  // radiosity to shoot next (incremental: unshot; regular: total B)
  std::vector<Rgb64> received_;
  DepositMix mix_;  // where the iteration's deposits landed (deposit_mix.h)
  std::vector<uint32_t> hits_;        // deposits at each element, all iterations
  std::vector<Vec2> occluderAnchors_;  // see IterationContext::occluderAnchors
  std::vector<uint8_t> splitMarks_;   // leaves at an irradiance discontinuity, to split
  std::vector<uint8_t> refused_;      // leaves the memory budget kept from splitting
  double splitBudget_ = 0;            // eps Phi_max
  void splitAtDiscontinuities();
  // Sparse bookkeeping (active_sets.h): what push-pull visits, which elements may shoot.
  PatchActivity activity_;
  std::vector<uint32_t> visited_;     // patches the last push-pull visited, ascending
  bool clustersStale_ = true;         // cluster radiosity to recompute over all clusters
  std::vector<uint8_t> sourceMarks_;  // per element: may hold unshot radiosity
  std::vector<uint8_t> planarMirrors_;  // per patch: isExactlyPlanarMirror
  std::vector<Rgb> fromCluster_;      // per visited patch
  std::vector<double> totals_;        // per visited patch
  ClusterTables clusters_;
  void updateClusterRadiosity();
  float minArea_ = 0;
  MemoryBudget budget_{0};
  uint32_t linkCap_ = 0;  // per receiver: the settings' cap, lowered near the memory limit
  std::unique_ptr<LazyClusterReceivers> clusterReceivers_;
  // Per-iteration energy sums (sum of RGB, W).
  double escaped_ = 0, absorbedSpecular_ = 0, absorbedDiffuse_ = 0, reflected_ = 0;
  double absorbedMedia_ = 0, scatteredVolume_ = 0;  // in media; scattered by volume elements
  double deviation_ = 0, reference_ = 0;
};

void Solver::updateClusterRadiosity() {
  clusters_.updateRadiosity(sol_.hierarchy, unshot_, clustersStale_ ? nullptr : &visited_);
  clustersStale_ = false;
}

void Solver::rescanActivity() {
  const auto& elements = sol_.hierarchy.elements();
  activity_.clearFlags();
  for (uint32_t e = 0; e < elements.size(); ++e) {
    sourceMarks_[e] = !isBlack(unshot_[e]);
    const bool lit = !isBlack(sol_.radiosity[e]) || !isBlack(sol_.irradiance[e]);
    activity_.addFlags(elements[e].patch, uint8_t((sourceMarks_[e] ? PatchActivity::kUnshot : 0) |
                                                  (lit ? PatchActivity::kLit : 0)));
  }
  activity_.rebuildLive();
  clustersStale_ = true;
}

void Solver::growState() {
  const size_t n = sol_.hierarchy.elements().size();
  if (sol_.radiosity.capacity() < n) {  // once for all roots, not by doubling (1M on the country kitchen)
    const size_t capacity = std::max(n, sol_.hierarchy.elements().capacity());
    sol_.radiosity.reserve(capacity), sol_.irradiance.reserve(capacity), unshot_.reserve(capacity);
    occluderAnchors_.reserve(capacity), received_.reserve(capacity), hits_.reserve(capacity);
    splitMarks_.reserve(capacity), sourceMarks_.reserve(capacity), refused_.reserve(capacity);
  }
  while (sol_.radiosity.size() < n) {
    const SurfaceElement& e = sol_.hierarchy.elements()[sol_.radiosity.size()];
    if (e.parent == kNoIndex) {  // a new root: starts with its own emission only
      const Rgb emission = emissionOf(uint32_t(sol_.radiosity.size()));
      sol_.radiosity.push_back(emission);
      sol_.irradiance.push_back(Rgb(0.0f));
      unshot_.push_back(emission);
    } else {  // a child inherits its parent's averages until push-pull refines them
      sol_.radiosity.push_back(sol_.radiosity[e.parent]);
      sol_.irradiance.push_back(sol_.irradiance[e.parent]);
      unshot_.push_back(unshot_[e.parent]);
    }
    occluderAnchors_.push_back(Vec2{NAN, NAN});
    received_.push_back(Rgb64{});
    hits_.push_back(0);
    splitMarks_.push_back(0);
    refused_.push_back(0);
    sourceMarks_.push_back(!isBlack(unshot_.back()));
  }
}

bool Solver::descendsPastOccluder(uint32_t element) {
  SurfaceElement& e = sol_.hierarchy.mutableElements()[element];
  if (e.occluderState == kOccluderUntested)  // once per element, serially: deterministic
    e.occluderState = elementCrossedByGeometry(scene_, sol_.hierarchy, element, &sol_.statistics.rays)
                          ? kOccluderCrossed : kOccluderClear;
  return e.occluderState == kOccluderCrossed && e.area * 0.25f >= minArea_;
}

// Volume elements count as surface elements do (one of each is about as large).
bool Solver::maySplit(uint32_t leaf) {
  if (budget_.elementsFit(sol_.hierarchy.elements().size() + sol_.volumes.size() + 4)) return true;
  if (!refused_[leaf]) refused_[leaf] = 1, ++sol_.statistics.splitsRefused;
  return false;
}

uint32_t Solver::subdivide(uint32_t element) {
  const uint32_t first = sol_.hierarchy.subdivide(element);
  growState();
  return first;
}

void Solver::applyRecords(const std::vector<ParticleRecord>& records, std::vector<LinkDeposit>& deposits) {
  ElementHierarchy& h = sol_.hierarchy;
  for (const ParticleRecord& r : records) {
    sol_.statistics.rays += r.rays;
    escaped_ += r.escapedPower;
    absorbedSpecular_ += r.absorbedPower;
    absorbedMedia_ += r.absorbedInMedia;
    ElementId receiver;
    if (r.patch == kNoIndex) continue;  // escaped, absorbed, or deposited into a volume element (below)
    if (r.cluster != kNoIndex) {
      clusters_.receive(r.cluster, r.power);
      receiver = ElementId::make(ElementKind::Cluster, r.cluster);
    } else {
      uint32_t e = h.rootOf(r.patch, r.backSide);
      if (e == kNoIndex) {
        e = h.ensureBackRoot(r.patch);
        growState();
      }
      const bool isQuad = h.patches()[r.patch].isQuad;
      Vec2 st = r.uv;
      // Down to the depth the oracle chose, refining on demand.
      // At the memory limit (maySplit) a deposit stays at the leaf it reached.
      bool descend = true;
      for (int level = 0; level < r.depth && descend; ++level) {
        if (h.elements()[e].isLeaf() && !(descend = maySplit(e))) break;
        if (h.elements()[e].isLeaf()) subdivide(e);
        e = h.elements()[e].firstChild + uint32_t(ElementHierarchy::childContaining(isQuad, st));
      }
      // On below gradient splits, and below elements that geometry crosses or stands on
      // (occluder_split.h) down to the minimum area, so no receiver spans both sides of a wall.
      while (descend && (h.elements()[e].gradientSplit || descendsPastOccluder(e))) {
        if (h.elements()[e].isLeaf() && !(descend = maySplit(e))) break;
        if (h.elements()[e].isLeaf()) subdivide(e);
        e = h.elements()[e].firstChild + uint32_t(ElementHierarchy::childContaining(isQuad, st));
      }
      if (h.elements()[e].occluderState == kOccluderCrossed && std::isnan(occluderAnchors_[e].x))
        occluderAnchors_[e] = r.uv;  // the first hit: a point of the side that receives
      ++hits_[e];
      received_[e].add(r.power);
      mix_.add(h.rootOf(r.patch, r.backSide), e, r.uv);
      activity_.touch(r.patch);
      receiver = ElementId::make(ElementKind::Surface, e);
    }
    // The emitted light of a chain only gather rays find goes into a link of its own; what is
    // left of a pure emitter's particle is rounding (its share E / B is 1 up to a float's ulp).
    const Rgb caustic = r.causticPower, rest = r.power - caustic;
    if (!isBlack(caustic)) deposits.push_back({receiver, r.source, caustic, uint8_t(r.flags | kLinkCaustic)});
    if (isBlack(caustic) || sumComponents(rest) > 1e-6f * sumComponents(r.power))
      deposits.push_back({receiver, r.source, rest, r.flags});
  }
  if (volumes_.any())
    volumes_.applyRecords(sol_, records, deposits,
                          [&](uint32_t) { return budget_.elementsFit(h.elements().size() + sol_.volumes.size() + 8); });
}

// Returns the deposits made at e and below (all iterations); ORs the patch activity flags of
// e and below into `activity` and sets their source marks.
uint64_t Solver::pushPullElement(uint32_t e, Rgb fromCluster, Phase phase, float keep, float fresh, double totals[4],
                                 uint8_t& activity) {
  auto noteActivity = [&] {
    sourceMarks_[e] = !isBlack(unshot_[e]);
    const bool lit = !isBlack(sol_.radiosity[e]) || !isBlack(sol_.irradiance[e]);
    activity |= uint8_t((sourceMarks_[e] ? PatchActivity::kUnshot : 0) | (lit ? PatchActivity::kLit : 0));
  };
  const SurfaceElement element = sol_.hierarchy.elements()[e];
  const float area = element.area;
  received_[e] = Rgb64{};
  if (element.isLeaf()) {
    // The patch tree's share from the hits inside the leaf (deposit_mix.h); the clusters'
    // uniformly.
    const Rgb irradiance = fromCluster + mix_.leafIrradiance(sol_.hierarchy, e);
    mix_.clear(e);
    const Patch& patch = sol_.hierarchy.patches()[element.patch];
    const Rgb reflected = patch.albedo * irradiance;
    totals[0] += double(area) * sumComponents(irradiance - reflected);
    totals[1] += double(area) * sumComponents(reflected);
    if (phase == Phase::Incremental) {
      sol_.radiosity[e] += reflected;
      sol_.irradiance[e] += irradiance;
      unshot_[e] = reflected;
    } else {
      const Rgb estimate = emissionOf(e) + reflected;
      totals[2] += double(area) * std::fabs(sumComponents(estimate - sol_.radiosity[e]));
      totals[3] += double(area) * sumComponents(sol_.radiosity[e]);
      sol_.radiosity[e] = sol_.radiosity[e] * keep + estimate * fresh;
      sol_.irradiance[e] = sol_.irradiance[e] * keep + irradiance * fresh;
      unshot_[e] = sol_.radiosity[e];
    }
    noteActivity();
    return hits_[e];
  }
  // Push down, then pull the area averages back up (children have a quarter of the area).
  Rgb b{0.0f}, h{0.0f}, u{0.0f};
  uint64_t childHits[4], hits = hits_[e];
  for (uint32_t k = 0; k < 4; ++k) {
    const uint32_t c = element.firstChild + k;
    childHits[k] = pushPullElement(c, fromCluster, phase, keep, fresh, totals, activity);
    hits += childHits[k];
    b += sol_.radiosity[c];
    h += sol_.irradiance[c];
    u += unshot_[c];
  }
  sol_.radiosity[e] = b * 0.25f;
  sol_.irradiance[e] = h * 0.25f;
  unshot_[e] = u * 0.25f;
  noteActivity();
  // Discontinuity test on leaf children: a child whose irradiance differs from the mean of
  // its siblings by more than 3 standard errors (of the siblings' pooled deposits) and by a transfer
  // worth refining (A pi rho dH >= eps Phi_max) is split, so the boundary gets finer.
  const float mean = luminance(h * 0.25f);
  const float rho = luminance(sol_.hierarchy.patches()[element.patch].albedo);
  const float childArea = area * 0.25f;
  const uint64_t siblingHits = childHits[0] + childHits[1] + childHits[2] + childHits[3];
  if (childArea * 0.25f >= minArea_)
    for (uint32_t k = 0; k < 4; ++k) {
      const uint32_t c = element.firstChild + k;
      if (!sol_.hierarchy.elements()[c].isLeaf()) continue;
      const float difference = std::fabs(luminance(sol_.irradiance[c]) - mean);
      // Under "the siblings are equal" each would hold a quarter of their deposits.
      const float noise = mean / std::sqrt(std::max(1.0f, 0.25f * float(siblingHits)));
      if (difference > 3.0f * noise && childArea * kPi * rho * difference >= splitBudget_) splitMarks_[c] = 1;
    }
  return hits;
}

void Solver::splitAtDiscontinuities() {
  // In element order, so the arena grows the same way for any thread count.
  const uint32_t count = uint32_t(sol_.hierarchy.elements().size());
  forEachMarked(splitMarks_, count, [&](uint32_t e) {
    splitMarks_[e] = 0;
    if (!sol_.hierarchy.elements()[e].isLeaf() || !maySplit(e)) return;
    subdivide(e);
    sol_.hierarchy.mutableElements()[e].gradientSplit = 1;
    activity_.touch(sol_.hierarchy.elements()[e].patch);  // its new interior element takes fresh averages
  });
}

void Solver::pushPull(Phase phase, double regularWeight, double newWeight) {
  ElementHierarchy& h = sol_.hierarchy;
  // Only the patches that received, directly or through a cluster above, and those whose
  // values change without a deposit (active_sets.h): the rest would keep their bits.
  clusters_.touchReceivingPatches(h, activity_);
  activity_.takeVisits(phase == Phase::Incremental ? PatchActivity::kUnshot
                                                   : PatchActivity::kUnshot | PatchActivity::kLit,
                       visited_);
  // Clusters top-down: their irradiance reaches every member patch's front side (+0 below
  // clusters that received nothing; irradianceOf memoises each cluster once an iteration).
  fromCluster_.assign(visited_.size(), Rgb(0.0f));
  if (!clusters_.receivedClusters().empty())
    for (size_t i = 0; i < visited_.size(); ++i) {
      const uint32_t c = h.clusterOfPatch(visited_[i]);
      if (c != kNoIndex) fromCluster_[i] = clusters_.irradianceOf(h, c);
    }
  clusters_.endIteration();
  const float keep = float(regularWeight / (regularWeight + newWeight));
  const float fresh = float(newWeight / (regularWeight + newWeight));
  totals_.assign(visited_.size() * 4, 0.0);
  mix_.resolve(h, received_);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, visited_.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      const uint32_t p = visited_[i];
      if (!h.patches()[p].diffuse) continue;
      uint8_t activity = 0;
      pushPullElement(p, fromCluster_[i], phase, keep, fresh, &totals_[4 * i], activity);
      const uint32_t back = h.rootOf(p, true);
      if (back != kNoIndex)
        pushPullElement(back, Rgb(0.0f), phase, keep, fresh, &totals_[4 * i], activity);
      activity_.setFlags(p, activity);
    }
  });
  activity_.commit(visited_);
  // Summed in patch order: the same bits for any thread count (the patches not visited
  // would add +0).
  absorbedDiffuse_ = reflected_ = deviation_ = reference_ = 0;
  for (size_t i = 0; i < visited_.size(); ++i) {
    absorbedDiffuse_ += totals_[4 * i];
    reflected_ += totals_[4 * i + 1];
    deviation_ += totals_[4 * i + 2];
    reference_ += totals_[4 * i + 3];
  }
}

void Solver::run(const ProgressCallback& progress, const CancelToken* cancel,
                 const Pass1IterationCallback& onIteration) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  Pass1Statistics& stats = sol_.statistics;
  PhaseClock phaseClock(stats);
  auto phaseTime = [&](double Pass1PhaseSeconds::*phase) { phaseClock.mark(phase, elapsed()); };
  if (!(settings_.eps > 0) || !(settings_.minAreaFraction >= 0))
    throw InputError("pass 1: eps must be > 0 and the minimum area fraction >= 0");
  Pass1Settings& used = sol_.settings;
  used = settings_;
  if (used.particles == 0 && used.timeBudgetSeconds <= 0 && used.convergence <= 0) used.particles = 1'000'000;
  if (used.memoryLimitBytes == 0) used.memoryLimitBytes = defaultPass1MemoryLimit();
  budget_ = MemoryBudget(used.memoryLimitBytes);
  stats.memoryLimit = used.memoryLimitBytes;
  linkCap_ = used.maxLinksPerElement;
  ElementHierarchy& h = sol_.hierarchy;
  h.build(scene_, used.useClusters);
  // The light-leak guards as deposits need them: root occluder states in descendsPastOccluder,
  // the clusters' flags in the particle tracer (occluder_split.h).
  clusterReceivers_ = std::make_unique<LazyClusterReceivers>(scene_, h);
  planarMirrors_.resize(h.patches().size());
  for (size_t p = 0; p < h.patches().size(); ++p) planarMirrors_[p] = isExactlyPlanarMirror(scene_, h.patches()[p]) ? 1 : 0;
  // A time-bounded run shoots at least one particle per patch per iteration unless told not to
  // (timedIterationsCoverPatches: guided's pass 1, a sampling guide only); a smaller count would
  // change the results of time-bounded runs, so the rule stays the default.
  // Measured: bench/SPEED_ACCURACY.md, "Pass1Settings::timedIterationsCoverPatches".
  uint64_t perIteration = used.particlesPerIteration;
  if (perIteration == 0)
    perIteration = used.particles > 0                ? std::max<uint64_t>(10000, used.particles / 8)
                   : used.timedIterationsCoverPatches ? std::max<uint64_t>(used.timedParticlesPerIteration,
                                                                            h.patches().size())
                                                      : std::max<uint64_t>(used.timedParticlesPerIteration, 1000);
  used.particlesPerIteration = perIteration;
  sol_.sceneHash = hashSceneForPass1(scene_);
  minArea_ = used.minAreaFraction * h.totalDiffuseArea();
  volumes_.setUp(sol_, lights_);
  growState();
  clusters_.reset(h.clusters().size());
  activity_.reset(h.patches().size());
  rescanActivity();

  double emittedLuminance = 0;
  for (uint32_t e = 0; e < h.elements().size(); ++e) {
    stats.emittedPower += double(h.elements()[e].area) * sumComponents(unshot_[e]);
    emittedLuminance += double(h.elements()[e].area) * luminance(unshot_[e]);
  }
  for (const LightInfo& light : lights_.lights())
    if (light.kind != LightKind::Triangle) {
      stats.emittedPower += sumComponents(light.power);
      emittedLuminance += luminance(light.power);
    }
  if (!(stats.emittedPower > 0)) throw InputError("pass 1: the scene emits no light (no emitter, no punctual light)");

  // Until an iteration shoots, all the emitted power is unshot: a solve cancelled or out of
  // time before its first iteration must say so (and keep its energy bookkeeping balanced).
  stats.unshotPower = stats.emittedPower;
  stats.unshotFraction = 1.0;
  Phase phase = Phase::Incremental;
  double unshotPower = stats.emittedPower;
  double reflectedSoFar = 0;  // power diffuse surfaces have reflected in the incremental steps
  double regularWeight = 0, lastIterationSeconds = 0;
  IncrementalPlanner plan(h, used, perIteration);
  std::vector<ParticleRecord> records;
  std::vector<LinkDeposit> deposits;
  for (uint32_t iteration = 0; iteration < used.maxIterations; ++iteration) {
    if (cancel && cancel->cancelled()) break;
    // Stop when the next iteration (predicted to last as long as the previous) would overrun.
    const double limit = phase == Phase::Incremental
                             ? std::max(used.timeBudgetSeconds, used.incrementalTimeBudgetSeconds)
                             : used.timeBudgetSeconds;
    if (used.timeBudgetSeconds > 0 && elapsed() + lastIterationSeconds > limit) break;
    const double iterationStart = elapsed();
    if (used.particles > 0 && stats.particles >= used.particles) break;
    if (phase == Phase::Regular && used.convergence > 0 && stats.relativeStandardError > 0 &&
        stats.relativeStandardError < used.convergence)
      break;
    uint64_t count = phase == Phase::Regular ? perIteration
                     : plan.nextStep(iteration, stats.particles, unshotPower / stats.emittedPower,
                                     reflectedSoFar / stats.emittedPower);
    if (used.particles > 0) count = std::min<uint64_t>(count, used.particles - stats.particles);
    if (count == 0) break;
    const uint64_t countAsked = count;  // an iteration's records and deposits must fit too
    if (count > budget_.particlesThatFit()) count = budget_.particlesThatFit(), ++stats.iterationsShortened;

    IterationContext ctx{.scene = &scene_, .lights = &lights_, .hierarchy = &h, .settings = &used};
    // Emission (punctual lights too) in the first incremental iteration and every regular one.
    std::vector<ShootingSource> sources = collectShootingSources(
        lights_, h, sourceMarks_, unshot_, iteration == 0 || phase == Phase::Regular, &ctx.totalWeight);
    if (volumes_.any()) volumes_.appendSources(sol_, sources, ctx.totalWeight);
    if (sources.empty() || !(ctx.totalWeight > 0)) break;
    ctx.sources = &sources;
    ctx.iteration = iteration;
    ctx.particleCount = count;
    ctx.systematicOffset = RandomStream(used.seed, iteration, ~0ull).next1D();
    ctx.phiMax = float(emittedLuminance);
    ctx.minArea = minArea_;
    // A discontinuity is worth a split at a twentieth of the oracle's transfer budget: the
    // oracle alone stops where the power is small, not where it changes.
    splitBudget_ = 0.05 * used.eps * emittedLuminance;
    updateClusterRadiosity();
    ctx.elementRadiosity = &unshot_;
    ctx.clusterRadiosity = &clusters_.radiosity();
    ctx.occluderAnchors = &occluderAnchors_;
    ctx.planarMirrors = &planarMirrors_;
    ctx.clusterReceivers = clusterReceivers_.get();
    volumes_.describe(ctx, sol_, used.minAreaFraction);

    phaseTime(iteration == 0 ? &Pass1PhaseSeconds::setup : &Pass1PhaseSeconds::sources);
    records.assign(count, ParticleRecord{});
    constexpr uint64_t kChunk = 1024;
    tbb::parallel_for(tbb::blocked_range<uint64_t>(0, (count + kChunk - 1) / kChunk),
                      [&](const tbb::blocked_range<uint64_t>& chunks) {
                        for (uint64_t c = chunks.begin(); c < chunks.end(); ++c)
                          for (uint64_t j = c * kChunk; j < std::min(count, (c + 1) * kChunk); ++j)
                            records[j] = traceParticle(ctx, j);
                      });
    phaseTime(&Pass1PhaseSeconds::tracing);
    escaped_ = absorbedSpecular_ = absorbedMedia_ = 0;
    deposits.clear();
    deposits.reserve(count);
    applyRecords(records, deposits);
    phaseTime(&Pass1PhaseSeconds::records);
    const double newWeight = double(count);
    const float keepLinks = phase == Phase::Regular ? float(regularWeight / (regularWeight + newWeight)) : 1.0f;
    const float newLinks = phase == Phase::Regular ? float(newWeight / (regularWeight + newWeight)) : 1.0f;
    sol_.links.merge(deposits, keepLinks, newLinks, linkCap_, [this](ElementId id) { return sol_.parentOf(id); });
    budget_.note(stats, h.elements().size() + sol_.volumes.size(), sol_.links.size(), used.maxLinksPerElement, linkCap_,
                 countAsked, count);
    if (const uint32_t cap = budget_.linkCap(sol_.links.size(), linkCap_); cap < linkCap_)
      linkCap_ = stats.loweredLinkCap = cap;
    phaseTime(&Pass1PhaseSeconds::links);
    pushPull(phase, phase == Phase::Regular ? regularWeight : 0.0, newWeight);
    if (volumes_.any()) scatteredVolume_ = volumes_.pushPull(sol_, phase == Phase::Regular, keepLinks, newLinks);
    splitAtDiscontinuities();
    phaseTime(&Pass1PhaseSeconds::pushPull);

    stats.particles += count;
    ++stats.iterations;

    if (phase == Phase::Incremental) {
      ++stats.incrementalIterations;
      stats.escapedPower += escaped_;
      stats.absorbedPower += absorbedSpecular_ + absorbedDiffuse_ + absorbedMedia_;
      stats.absorbedInMediaPower += absorbedMedia_;
      // Light scattered by volume elements is still to shoot, as surfaces' reflected light is.
      const double reshot = reflected_ + scatteredVolume_;
      plan.observe(stats.incrementalIterations, unshotPower / stats.emittedPower, reshot / stats.emittedPower);
      unshotPower = reshot;
      reflectedSoFar += reshot;
      stats.unshotPower = unshotPower;
      stats.unshotFraction = unshotPower / stats.emittedPower;
      if (stats.unshotFraction < used.incrementalUnshotFraction &&
          unshotPower < used.incrementalUnshotFraction * reflectedSoFar) {
        // From now on shoot the total radiosity; the incremental result counts with the
        // particles it took.
        phase = Phase::Regular;
        regularWeight = double(stats.particles);
        unshot_ = sol_.radiosity;
        volumes_.beginRegular(sol_);
        rescanActivity();
      }
    } else {
      if (reference_ > 0)
        stats.relativeStandardError = deviation_ / reference_ * std::sqrt(newWeight / (regularWeight + newWeight));
      regularWeight += newWeight;
    }
    stats.linksMergedIntoParents = sol_.links.mergedIntoParents();
    stats.seconds = elapsed();
    lastIterationSeconds = stats.seconds - iterationStart;
    if (progress) progress(pass1ProgressUpdate(sol_, phase == Phase::Incremental));
    if (onIteration) {
      sol_.prepareQueries();  // the cluster sampling table follows the hierarchy
      onIteration(sol_, stats.iterations);
    }
  }
  stats.unshotDecay = plan.decay();  // and, unfinished, what finishing would take:
  if (phase == Phase::Incremental) plan.report(stats, stats.unshotFraction, reflectedSoFar / stats.emittedPower);
  // Unfinished: what is still to shoot, so that pass 2 can make up the light it would give.
  if (phase == Phase::Incremental) sol_.unshotRadiosity = unshot_;
  h.setLeakGuards(clusterReceivers_->decided(), clusterReceivers_->rays());
  stats.rays += clusterReceivers_->rays();
  sol_.prepareQueries();
  if (volumes_.any()) volumes_.storeFlow(sol_);
  measureOpenVolume(scene_, sol_);
  phaseTime(&Pass1PhaseSeconds::finish);
  stats.seconds = elapsed();
}

}  // namespace

Pass1Solution solvePass1(const RenderScene& scene, const Pass1Settings& settings, const ProgressCallback& progress,
                         const CancelToken* cancel, const Pass1IterationCallback& onIteration) {
  Pass1Solution solution;
  Solver solver(scene, settings, solution);
  solver.run(progress, cancel, onIteration);
  return solution;
}

}  // namespace twopass
