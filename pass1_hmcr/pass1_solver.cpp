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
#include "pass1_hmcr/solver_state.h"
#include "pass1_hmcr/volume_state.h"
#include "pass1_solution/specular_chain.h"
#include "pass1_solution/volume_march.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass::pass1detail {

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

}  // namespace twopass::pass1detail

namespace twopass {

Pass1Solution solvePass1(const RenderScene& scene, const Pass1Settings& settings, const ProgressCallback& progress,
                         const CancelToken* cancel, const Pass1IterationCallback& onIteration) {
  Pass1Solution solution;
  pass1detail::Solver solver(scene, settings, solution);
  solver.run(progress, cancel, onIteration);
  return solution;
}

}  // namespace twopass
