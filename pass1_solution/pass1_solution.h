// The result of pass 1: the element trees with their radiosity and irradiance, the links,
// the settings used and statistics; plus the queries pass 2 and the first-pass image need.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/math.h"
#include "pass1_solution/element_hierarchy.h"
#include "pass1_solution/link_store.h"
#include "pass1_solution/pass1_settings.h"
#include "pass1_solution/volume_elements.h"

namespace twopass {

class RenderScene;

// Pass 1's phases: before the first particle (hierarchy, leak guards, tables); tracing
// particles; each iteration's bookkeeping: from the end of the last one to the first particle
// (shooting table, phase change, progress), records applied, links merged and capped,
// push-pull and splits; after the last iteration (the sampling tables).
struct Pass1PhaseSeconds {
  double setup = 0, tracing = 0, sources = 0, records = 0, links = 0, pushPull = 0, finish = 0;
};

struct Pass1Statistics {
  uint32_t iterations = 0;
  uint32_t incrementalIterations = 0;
  uint64_t particles = 0;
  // Rays pass 1 traced (particle path segments, penumbra shadow rays, and the light-leak
  // guard rays of occluder_split.h); not kept in the solution file (0 after loading one).
  uint64_t rays = 0;
  double seconds = 0;
  // Energy bookkeeping (luminance-free: sums of RGB, W). Emitted = absorbed + escaped +
  // unshot (still to be distributed) during the incremental phase.
  double emittedPower = 0;
  double absorbedPower = 0;   // by diffuse surfaces (1 - rho), by mirrors / glass and in media
  // The part of absorbedPower absorbed in participating media (kept in the file since version 5).
  // In a coloured medium a free flight weighs the channels (media/medium.h), so one particle's
  // share can be negative; the sum balances exactly and its expectation is the absorption.
  double absorbedInMediaPower = 0;
  double escapedPower = 0;    // left the scene
  double unshotPower = 0;     // reflected power not yet shot when the incremental phase ended
  double unshotFraction = 0;  // of the emitted power, at the end
  double relativeStandardError = 0;  // per-element error estimate, optimistic (Pass1Settings::convergence); 0 if no regular phase
  uint64_t linksMergedIntoParents = 0;
  // The incremental phase's plan (pass1_hmcr/incremental_plan.h), kept in the solution file
  // since its version 4. unshotDecay: the factor by which an incremental step was
  // last seen (or, before two steps, assumed) to multiply the unshot power, about the mean
  // albedo the light meets. When the phase did not finish: the steps it still needed, their
  // particles at its last scale, and the smallest particle budget that would finish it.
  double unshotDecay = 0;
  uint32_t incrementalIterationsLeft = 0;
  uint64_t incrementalParticlesLeft = 0;
  uint64_t incrementalMinimumParticles = 0;
  // Where the time went (not kept in the solution file): wall clock, the process's CPU time, and
  // the calling thread's CPU time (on an idle machine about the wall time, under load an upper
  // bound of it: the calling thread takes more of the parallel work when the others wait).
  Pass1PhaseSeconds wallSeconds, cpuSeconds, callerCpuSeconds;
  // The memory budget (pass1_hmcr/memory_budget.h; not kept in the solution file): the limit
  // used, the most pass 1 counted at once, and what the limit stopped: leaves kept from splitting, the
  // per-receiver link cap it lowered to (0: never lowered), iterations shortened. `memoryWanted`:
  // a lower bound on the limit under which nothing would have stopped.
  uint64_t memoryLimit = 0, memoryPeak = 0, memoryWanted = 0;
  uint64_t splitsRefused = 0, iterationsShortened = 0;
  uint32_t loweredLinkCap = 0;
};

// Corner values for smooth shading, per leaf (3 or 4 slots from offset[leaf]): reflected
// radiosity and irradiance. Built from a (const) solution, so a caller that must not touch
// the solution (the progressive preview) can keep its own table.
struct CornerValues {
  std::vector<uint32_t> offset;  // per element; kNoIndex for interior elements
  std::vector<Rgb> radiosity;
  std::vector<Rgb> irradiance;
  bool empty() const { return offset.empty(); }
  size_t bytesUsed() const { return offset.capacity() * 4 + (radiosity.capacity() + irradiance.capacity()) * sizeof(Rgb); }
};

// The corner interpolation at local coordinates st of a leaf whose corner values start at c:
// bilinear on quads (corners (0,0) (1,0) (1,1) (0,1)), barycentric on triangles.
inline Rgb interpolateCorners(const Rgb* c, bool quad, Vec2 st) {
  const float s = std::clamp(st.x, 0.0f, 1.0f), t = std::clamp(st.y, 0.0f, 1.0f);
  if (quad) return c[0] * ((1 - s) * (1 - t)) + c[1] * (s * (1 - t)) + c[2] * (s * t) + c[3] * ((1 - s) * t);
  const float w0 = std::max(0.0f, 1 - s - t);
  return (c[0] * w0 + c[1] * s + c[2] * t) / (w0 + s + t);
}

// A link arriving at a receiver, with enough of the source to sample a point on it.
struct LinkView {
  const Link* link;
  ElementId receiver;  // the leaf itself or one of its ancestors (element or cluster)
};

class Pass1Solution {
 public:
  Pass1Settings settings;
  Pass1Statistics statistics;
  uint64_t sceneHash = 0;
  ElementHierarchy hierarchy;
  // Per surface element (leaves and interior elements; interior ones hold area averages):
  std::vector<Rgb> radiosity;   // B including emission, W/m^2
  std::vector<Rgb> irradiance;  // incident irradiance H, W/m^2 (B = E + rho H at leaves)
  LinkStore links;
  // Per surface element, only when pass 1 stopped in its incremental phase (a short budget):
  // the reflected radiosity its last step deposited, not yet shot. The light that would
  // still come of it is missing from `radiosity`; final's gather makes it up (the unshot
  // continuation, pass2_gather/gather_tracer.h). Empty when the incremental phase finished.
  std::vector<Rgb> unshotRadiosity;
  // The volume elements of the scattering media (volume_elements.h) and, per volume element,
  // the power scattered in it, W (interior elements: the sum of their children).
  VolumeElements volumes;
  std::vector<Rgb> volumePower;
  // Per volume element, the share of its box that is open medium rather than the inside of
  // solid objects or the space behind walls (measureOpenVolume, volume_march.h): derived from
  // the scene, not saved. Empty: the whole box.
  std::vector<float> volumeOpenShare;
  // Per volume element, the mean direction of travel of the light scattered in it (power-
  // weighted, length <= 1; zero where it came from every side): it scatters on about that
  // direction by the phase function with asymmetry g |flow|, the first moment exactly.
  std::vector<Vec3> volumeFlow;
  // In-scattered radiance of a volume element: its scattered power over 4 pi times the
  // open part of its volume, W/(m^3 sr) (sigma_s / (4 pi) x fluence; exact for g = 0, the
  // isotropic average otherwise).
  Rgb inScatteredRadiance(uint32_t volumeElement) const;
  // ... and the part of it that travels in direction `towards` (unit): 4 pi times the phase
  // function about the element's flow, W/(m^3 sr).
  Rgb inScatteredRadiance(uint32_t volumeElement, Vec3 towards) const;

  // The leaf holding the light leaving `triangle` at barycentrics (b1, b2) on the given
  // side; invalid when the surface is specular (no elements) or that side was never lit.
  ElementId leafAt(uint32_t triangle, float b1, float b2, bool frontFace) const;
  Rgb radiosityOf(ElementId element) const;   // including emission
  Rgb reflectedRadiosityOf(ElementId element) const;  // excluding emission
  Rgb irradianceOf(ElementId element) const;
  Rgb emittedRadiosityOf(ElementId element) const;   // pi L_e of the element's side
  Rgb unshotRadiosityOf(ElementId element) const;    // 0 for a finished pass 1
  // The reflected power still missing over the reflected power held, estimated from the
  // unshot power U and the albedo d it meets (area- and power-weighted over the leaves):
  // U d / (1 - d) / reflected, d at most kMaxMissingDecay. 0 for a finished pass 1.
  double missingLightRatio() const;
  static constexpr double kMaxMissingDecay = 0.95;

  // Smooth (Gouraud-style) value at a surface point: interpolation of the leaf's corner
  // values (linear on triangles, bilinear on quads). Corners are welded over a smooth surface
  // (neighbouring patches of one material and side, normals within 3 degrees, joined through
  // shared corners); a corner is the area-weighted average of the leaves touching it, unless
  // it lies strictly inside a leaf edge (a T-junction between levels, or a mesh T-junction at
  // any ratio along a patch edge), where it takes that edge's linear interpolation. So the
  // field is continuous across every leaf edge and every shared patch edge of the surface.
  // Needs buildCornerValues(). Returns reflected radiosity or irradiance.
  Rgb smoothReflectedRadiosity(uint32_t triangle, float b1, float b2, bool frontFace) const;
  Rgb smoothIrradiance(uint32_t triangle, float b1, float b2, bool frontFace) const;
  void buildCornerValues();
  bool hasCornerValues() const { return !corners_.empty(); }
  const CornerValues& cornerValues() const { return corners_; }
  // The same from an explicit table (computeCornerValues() of this solution's current state).
  CornerValues computeCornerValues() const;
  Rgb smoothReflectedRadiosity(const CornerValues& corners, uint32_t triangle, float b1, float b2,
                               bool frontFace) const;
  Rgb smoothIrradiance(const CornerValues& corners, uint32_t triangle, float b1, float b2, bool frontFace) const;

  // Links arriving at `leaf`, its ancestor elements and its ancestor clusters.
  void linksArriving(ElementId leaf, std::vector<LinkView>& out) const;
  // Area of a link source (surface element or cluster; 0 for punctual lights).
  float sourceArea(ElementId source) const;
  // A uniform point on a source element (clusters: a member patch chosen by area, then
  // uniform on it); returns the point and its normal, and the area density 1 / area.
  Vec3 sampleSourcePoint(ElementId source, Vec2 u, Vec3* normal, float* pdfArea) const;
  // The parent of an element or cluster (invalid at the top; lights have none).
  ElementId parentOf(ElementId id) const;

  size_t leafCount() const;
  size_t bytesUsed() const;

  // Called by the solver and the file loader.
  void prepareQueries();

 private:
  Rgb smoothValue(const CornerValues& corners, ElementId leaf, uint32_t triangle, float b1, float b2,
                  bool wantIrradiance) const;
  std::vector<double> clusterAreaPrefix_;  // over hierarchy.clusterPatchOrder()
  CornerValues corners_;  // built by buildCornerValues()
};

// A hash of everything pass 1 depends on: positions, shading normals, uvs, triangles,
// materials, textures (with their samplers), lights, and the media (for batches of frames).
uint64_t hashSceneForPass1(const RenderScene& scene);

// A hash of what pass 2 reads of a solution (its scene's hash, radiosity, irradiance and
// links): equal for the same solution computed again (pass 1 is deterministic under a
// particle budget) or loaded from its file, different for another solution.
uint64_t hashSolution(const Pass1Solution& solution);

}  // namespace twopass
