// Scenes and analytic answers shared by the pass-1 tests (REFERENCES.md).
#pragma once

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/rng.h"
#include "pass1_solution/pass1_solution.h"
#include "pass1_hmcr/pass1_solver.h"
#include "scene/render_scene.h"
#include "scene/scene_builder.h"

namespace twopass::pass1test {

inline Material diffuse(Rgb albedo, Rgb emission = Rgb(0.0f)) {
  Material m;
  m.kind = MaterialKind::Diffuse;
  m.baseColor = albedo;
  m.emission = emission;
  return m;
}

// Howell: directly opposed parallel rectangles a x b at gap c.
inline double formFactorOpposed(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double x2 = X * X, y2 = Y * Y;
  return 2.0 / (M_PI * X * Y) *
         (std::log(std::sqrt((1 + x2) * (1 + y2) / (1 + x2 + y2))) + X * std::sqrt(1 + y2) * std::atan(X / std::sqrt(1 + y2)) +
          Y * std::sqrt(1 + x2) * std::atan(Y / std::sqrt(1 + x2)) - X * std::atan(X) - Y * std::atan(Y));
}

// The patches of an object's triangles, each once, in first-seen order.
inline std::vector<uint32_t> patchesOf(const Pass1Solution& s, const SceneDescription& d, size_t object) {
  const SceneObject& o = d.objects[object];
  std::vector<uint32_t> patches;
  for (uint32_t t = o.firstTriangle; t < o.firstTriangle + o.triangleCount; ++t) {
    const uint32_t p = s.hierarchy.patchOfTriangle(t);
    if (std::find(patches.begin(), patches.end(), p) == patches.end()) patches.push_back(p);
  }
  return patches;
}

// Power (sum of RGB) the front side of an object's patches received in the solution:
// sum over its patch roots of area x irradiance (the roots hold area averages).
inline double receivedPower(const Pass1Solution& s, const SceneDescription& d, size_t object) {
  double total = 0;
  for (const uint32_t p : patchesOf(s, d, object))
    total += double(s.hierarchy.patches()[p].area) * sumComponents(s.irradiance[p]);
  return total;
}

// Area-weighted mean radiosity (sum of RGB / 3 would hide colour: returned per channel).
inline Rgb meanRadiosity(const Pass1Solution& s, const SceneDescription& d, size_t object) {
  Rgb sum{0.0f};
  double area = 0;
  for (const uint32_t p : patchesOf(s, d, object)) {
    sum += s.radiosity[p] * s.hierarchy.patches()[p].area;
    area += s.hierarchy.patches()[p].area;
  }
  return sum / float(area);
}

// Adds the quad with its vertices reordered, if needed, so its front faces `towards`
// (sign +1) or away from it (sign -1).
inline void addOrientedQuad(SceneDescription& d, Vec3 a, Vec3 b, Vec3 c, Vec3 e, uint32_t material, Vec3 towards,
                            float sign, const std::string& name) {
  const Vec3 n = cross(b - a, c - a);
  const Vec3 centre = (a + b + c + e) * 0.25f;
  if (dot(n, towards - centre) * sign >= 0) addQuad(d, a, b, c, e, material, name);
  else addQuad(d, a, e, c, b, material, name);
}

// The Cornell box of REFERENCES.md in metres. Objects named floor, ceiling (four pieces
// around the lamp's hole), back, right (green), left (red), light, short-*, tall-*.
inline SceneDescription cornellBox(bool blocks, Rgb lampRadiance = Rgb(17.2f, 11.5f, 3.0f)) {
  SceneDescription d;
  const uint32_t white = addMaterial(d, diffuse(Rgb(0.738f, 0.736f, 0.735f)));
  const uint32_t green = addMaterial(d, diffuse(Rgb(0.088f, 0.398f, 0.085f)));
  const uint32_t red = addMaterial(d, diffuse(Rgb(0.472f, 0.047f, 0.049f)));
  const uint32_t lamp = addMaterial(d, diffuse(Rgb(0.0f), lampRadiance));
  auto mm = [](float x, float y, float z) { return Vec3(x, y, z) * 0.001f; };
  const Vec3 roomCentre = mm(278, 274, 280);
  addOrientedQuad(d, mm(552.8f, 0, 0), mm(0, 0, 0), mm(0, 0, 559.2f), mm(549.6f, 0, 559.2f), white, roomCentre, 1, "floor");
  // The ceiling with the lamp's hole cut out (four rectangles), so no ceiling element
  // averages the dark area behind the lamp into the visible ceiling.
  const float holeX0 = 213, holeX1 = 343, holeZ0 = 227, holeZ1 = 332, top = 548.8f;
  const float pieces[4][4] = {{0, 556, 0, holeZ0}, {0, 556, holeZ1, 559.2f}, {0, holeX0, holeZ0, holeZ1},
                              {holeX1, 556, holeZ0, holeZ1}};
  for (const auto& r : pieces)
    addOrientedQuad(d, mm(r[0], top, r[2]), mm(r[1], top, r[2]), mm(r[1], top, r[3]), mm(r[0], top, r[3]), white,
                    roomCentre, 1, "ceiling");
  addOrientedQuad(d, mm(549.6f, 0, 559.2f), mm(0, 0, 559.2f), mm(0, 548.8f, 559.2f), mm(556, 548.8f, 559.2f), white,
                  roomCentre, 1, "back");
  addOrientedQuad(d, mm(0, 0, 559.2f), mm(0, 0, 0), mm(0, 548.8f, 0), mm(0, 548.8f, 559.2f), green, roomCentre, 1, "right");
  addOrientedQuad(d, mm(552.8f, 0, 0), mm(549.6f, 0, 559.2f), mm(556, 548.8f, 559.2f), mm(556, 548.8f, 0), red,
                  roomCentre, 1, "left");
  addOrientedQuad(d, mm(343, 548.8f, 227), mm(343, 548.8f, 332), mm(213, 548.8f, 332), mm(213, 548.8f, 227), lamp,
                  mm(278, 0, 279.5f), 1, "light");
  if (blocks) {
    const Vec3 shortCentre = mm(186, 82.5f, 169), tallCentre = mm(368, 165, 351);
    addOrientedQuad(d, mm(130, 165, 65), mm(82, 165, 225), mm(240, 165, 272), mm(290, 165, 114), white, shortCentre, -1,
                    "short-top");
    const float shortSides[4][12] = {{290, 0, 114, 290, 165, 114, 240, 165, 272, 240, 0, 272},
                                     {130, 0, 65, 130, 165, 65, 290, 165, 114, 290, 0, 114},
                                     {82, 0, 225, 82, 165, 225, 130, 165, 65, 130, 0, 65},
                                     {240, 0, 272, 240, 165, 272, 82, 165, 225, 82, 0, 225}};
    for (const auto& q : shortSides)
      addOrientedQuad(d, mm(q[0], q[1], q[2]), mm(q[3], q[4], q[5]), mm(q[6], q[7], q[8]), mm(q[9], q[10], q[11]), white,
                      shortCentre, -1, "short-side");
    addOrientedQuad(d, mm(423, 330, 247), mm(265, 330, 296), mm(314, 330, 456), mm(472, 330, 406), white, tallCentre, -1,
                    "tall-top");
    const float tallSides[4][12] = {{423, 0, 247, 423, 330, 247, 472, 330, 406, 472, 0, 406},
                                    {472, 0, 406, 472, 330, 406, 314, 330, 456, 314, 0, 456},
                                    {314, 0, 456, 314, 330, 456, 265, 330, 296, 265, 0, 296},
                                    {265, 0, 296, 265, 330, 296, 423, 330, 247, 423, 0, 247}};
    for (const auto& q : tallSides)
      addOrientedQuad(d, mm(q[0], q[1], q[2]), mm(q[3], q[4], q[5]), mm(q[6], q[7], q[8]), mm(q[9], q[10], q[11]), white,
                      tallCentre, -1, "tall-side");
  }
  return d;
}

inline size_t objectNamed(const SceneDescription& d, const std::string& name) {
  for (size_t o = 0; o < d.objects.size(); ++o)
    if (d.objects[o].name == name) return o;
  return d.objects.size();
}

// Largest relative gap between an interior element's radiosity and its children's mean.
inline double worstPullError(const Pass1Solution& s) {
  double worst = 0;
  const auto& elements = s.hierarchy.elements();
  for (uint32_t e = 0; e < elements.size(); ++e) {
    if (elements[e].isLeaf()) continue;
    Rgb mean{0.0f};
    for (uint32_t k = 0; k < 4; ++k) mean += s.radiosity[elements[e].firstChild + k] * 0.25f;
    const double scale = std::max(1e-6, double(sumComponents(s.radiosity[e])));
    worst = std::max(worst, std::fabs(double(sumComponents(mean - s.radiosity[e]))) / scale);
  }
  return worst;
}

// The vertices of a 4 x 4 grid over [0, 1]^2 on the floor plane y = 0 whose interior vertices
// are jittered by up to +-0.06 (fixed seed): a floor of irregular triangles.
inline std::array<std::array<Vec3, 5>, 5> jitteredFloorGrid() {
  constexpr int kCells = 4;
  std::array<std::array<Vec3, 5>, 5> grid;
  RandomStream jitter(11, 0, 0);
  for (int i = 0; i <= kCells; ++i)
    for (int j = 0; j <= kCells; ++j) {
      const Vec2 u = jitter.next2D();
      const bool interior = i > 0 && i < kCells && j > 0 && j < kCells;
      const float dx = interior ? (u.x - 0.5f) * 0.12f : 0.0f, dz = interior ? (u.y - 0.5f) * 0.12f : 0.0f;
      grid[size_t(i)][size_t(j)] = {float(i) / kCells + dx, 0.0f, float(j) / kCells + dz};
    }
  return grid;
}

// solvePass1 on exactly `threads` worker threads (determinism tests).
inline Pass1Solution solveWithThreads(const RenderScene& scene, const Pass1Settings& settings, int threads) {
  tbb::task_arena arena(threads);
  Pass1Solution solution;
  arena.execute([&] { solution = solvePass1(scene, settings); });
  return solution;
}

}  // namespace twopass::pass1test
