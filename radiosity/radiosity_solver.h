// Progressive refinement (Cohen et al. 1988) on the uniform mesh: repeatedly the element side
// with the largest unshot power (sum of RGB) shoots it to every vertex of the mesh; the form
// factor from a receiving vertex to the shooter is Wallace et al.'s (1989) ray-cast sum over
// n sample points of the shooter, dF = w cos_r cos_s / (pi r^2 + w), w = A_s / n, each
// sample's visibility one Embree shadow ray. A vertex takes the light on the side facing the
// sample, so both sides of every surface are lit. A vertex on the boundary of its plane's
// mesh receives at the mean centroid of its elements instead of at itself: where a wall
// stands on a floor the irradiance at the contact edge is exactly 0 (the floor is seen edge
// on) while the elements along it are lit, so the vertex value would lose their light
// (measured: 8% of every shot in the furnace with 0.4 m elements). Inside a plane's mesh
// that mean is the vertex itself. An element receives its area times the
// mean of its vertices' new irradiance; of that it keeps albedo x as unshot power and absorbs
// the rest.
//
// Punctual lights (point, spot, directional) are shooters too, as the lecture's point sources:
// each shoots its whole power once, when it holds the largest unshot power, to every vertex
// by one shadow ray (irradiance I cos / r^2, or E cos for the sun); what misses the mesh is
// lost (a directional light's power is its irradiance over the scene's cross-section).
//
// The shooter is found by a scan over all element sides after each shot, in the same serial
// loop that adds each element's new light: every shot changes every receiver's unshot power,
// so a heap would need one update per element per shot (O(E log E)) where the scan is O(E),
// and the shot itself costs E x n rays. Ties go to the lowest index.
//
// Deterministic for any thread count: each vertex's sum is made by one task, in sample
// order; the totals are summed serially in element order. Sample points come from
// (seed, shot, vertex) (core/rng.h).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "core/cancel.h"
#include "core/math.h"
#include "core/progress.h"
#include "radiosity/radiosity_mesh.h"
#include "radiosity/radiosity_settings.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"

namespace twopass {

// Powers are sums of the three channels, in watts.
struct RadiosityStatistics {
  uint64_t shots = 0;
  uint64_t rays = 0;
  double seconds = 0;        // the solve, the mesh included
  double meshSeconds = 0;
  double emittedPower = 0;   // the emitters' total, = absorbed + unshot + lost
  double absorbedPower = 0;  // by the elements, (1 - albedo) of what they received
  double unshotPower = 0;
  // Shot but received by no element: escaped through openings, or the form factors' error
  // (negative where they sum above 1).
  double lostPower = 0;
  double shotPower = 0;      // the sum of every shot's power
  // When the unshot fraction first fell to 1% and 0.1% (seconds from the start; -1: never).
  double secondsToUnshot1 = -1, secondsToUnshot01 = -1;
  uint64_t shotsToUnshot1 = 0, shotsToUnshot01 = 0;
  size_t bytes = 0;          // mesh and solution arrays
  bool interrupted = false;  // stopped by cancellation
  double unshotFraction() const { return emittedPower > 0 ? unshotPower / emittedPower : 0; }
};

struct RadiositySolution {
  RadiosityMesh mesh;
  std::vector<Rgb> irradiance;  // per vertex side, [2 v + side] (side 1: back), W/m^2
  std::vector<Rgb> unshot;      // per element side, [2 e + side], W
  std::vector<uint8_t> lit;     // per element side: has emitted or received light
  RadiosityStatistics statistics;

  // Cohen et al.'s ambient term as an irradiance: the unshot power spread over the lit area,
  // times 1 / (1 - mean albedo of the lit area), per channel. What the unshot light would add
  // once reflected everywhere, so progressive images are not dark early on.
  Rgb ambientIrradiance() const;
  // B = exitance + albedo x H at vertex k of the element, on a side.
  Rgb vertexRadiosity(uint32_t element, int k, int side) const;
};

struct RadiosityShot {
  uint64_t index = 0;  // 0 for the first shot
  int32_t light = -1;  // a punctual light's index in LightSampler::lights(); -1: an element side shot
  uint32_t element = 0;
  uint8_t side = 0;
  Rgb power{0.0f};        // the unshot power it shot
  double receivedPower = 0;  // what the elements received of it
};

class RadiositySolver {
 public:
  // Builds the mesh (validating the settings; element size 0: the scene's default) and loads
  // the emitters' power as unshot.
  RadiositySolver(const RenderScene& scene, const RadiositySettings& settings);
  // One shot from the element side of largest unshot power; nullopt once none is left.
  std::optional<RadiosityShot> shootNext();
  // The largest unshot power (sum of RGB) of any element side or punctual light (the next shooter).
  float largestUnshot() const;
  // The punctual lights not shot yet, with their power (LightSampler::lights() indices).
  const std::vector<std::pair<uint32_t, Rgb>>& unshotLights() const { return unshotLights_; }
  const RadiositySolution& solution() const { return solution_; }
  RadiosityStatistics& statistics() { return solution_.statistics; }  // for the solve's stopping and timing
  RadiositySolution take() { return std::move(solution_); }

 private:
  bool visible(Vec3 from, Vec3 fromNormal, Vec3 to, Vec3 toNormal) const;
  void receiverIrradiance(uint32_t shooter, uint8_t side, Rgb unshotRadiosity, uint64_t shot);
  void lightIrradiance(uint32_t light);
  // Adds the shot's new irradiance to the elements and finds the next shooter.
  void distribute(RadiosityShot& shot);
  // The unshot light of largest power, if it outweighs the best element side.
  std::optional<size_t> nextLight() const;

  const RenderScene& scene_;
  RadiositySettings settings_;
  bool hasBoundaries_ = false;  // index-matched surfaces that visibility must pass through
  RadiositySolution solution_;
  std::vector<Rgb> newIrradiance_;  // per vertex side, of the current shot
  std::vector<Vec3> receivePoints_; // per vertex: where it receives (see above)
  uint32_t next_ = 0;               // the element side (2 e + side) to shoot next
  LightSampler lights_;
  std::vector<std::pair<uint32_t, Rgb>> unshotLights_;  // punctual lights not shot yet
};

using RadiosityShotCallback = std::function<void(const RadiositySolver&, const RadiosityShot&)>;

// Shoots until the unshot fraction is at most settings.unshotFraction, the time budget or
// maxShots is spent, or `cancel` fires (then statistics.interrupted).
RadiositySolution solveRadiosity(const RenderScene& scene, const RadiositySettings& settings,
                                 const ProgressCallback& progress = {}, const CancelToken* cancel = nullptr,
                                 const RadiosityShotCallback& onShot = {});

}  // namespace twopass
