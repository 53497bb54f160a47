// Scenes with analytic answers for the path tracer tests, built in code (metres).
#pragma once

#include <cmath>
#include <vector>

#include "core/math.h"
#include "image/rendered_image.h"
#include "scene/scene_builder.h"
#include "scene/scene_description.h"

namespace twopass::test {

inline Material diffuse(Rgb albedo, Rgb emission = Rgb(0.0f)) {
  Material m;
  m.kind = MaterialKind::Diffuse;
  m.baseColor = albedo;
  m.emission = emission;
  return m;
}

// An invisible boundary (glass of index 1, untinted) around `medium`, appended to the scene.
inline uint32_t addMediumMaterial(SceneDescription& scene, HomogeneousMedium medium) {
  scene.media.push_back(std::move(medium));
  Material m;
  m.name = scene.media.back().name;
  m.kind = MaterialKind::Dielectric;
  m.ior = 1.0f;
  m.baseColor = Rgb(1.0f);
  m.interiorMedium = uint32_t(scene.media.size() - 1);
  return addMaterial(scene, m);
}

inline HomogeneousMedium homogeneous(const std::string& name, Rgb sigmaA, Rgb sigmaS, float g = 0.0f) {
  return HomogeneousMedium{name, sigmaA, sigmaS, g};
}

inline Camera lookAt(Vec3 position, Vec3 forward, Vec3 up, float yfov) {
  Camera c;
  c.name = "test";
  c.position = position;
  c.forward = normalize(forward);
  c.up = normalize(up);
  c.yfov = yfov;
  return c;
}

// A closed unit box [0,1]^3 facing inwards, every face emitting `emission` with albedo rho.
inline SceneDescription furnaceBox(float rho, float emission) {
  SceneDescription scene;
  addBox(scene, Vec3(0.0f), Vec3(1.0f), addMaterial(scene, diffuse(Rgb(rho), Rgb(emission))), true, "furnace");
  return scene;
}

// A closed triangulated sphere (icosahedron subdivided `levels` times), outward facing.
inline void addIcosphere(SceneDescription& scene, Vec3 centre, float radius, int levels, uint32_t material) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  struct Face {
    Vec3 a, b, c;
  };
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  std::vector<Face> faces;
  for (const auto& face : f) faces.push_back({normalize(v[face[0]]), normalize(v[face[1]]), normalize(v[face[2]])});
  for (int level = 0; level < levels; ++level) {
    std::vector<Face> finer;
    for (const Face& face : faces) {
      const Vec3 ab = normalize(face.a + face.b), bc = normalize(face.b + face.c), ca = normalize(face.c + face.a);
      finer.push_back({face.a, ab, ca});
      finer.push_back({face.b, bc, ab});
      finer.push_back({face.c, ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces = std::move(finer);
  }
  for (const Face& face : faces) {
    Vec3 a = centre + face.a * radius, b = centre + face.b * radius, c = centre + face.c * radius;
    if (dot(cross(b - a, c - a), a - centre) < 0) std::swap(b, c);  // outward winding
    addTriangle(scene, a, b, c, material, "sphere");
  }
}

// The Cornell box of REFERENCES.md in metres, blocks removed, the ceiling with a hole
// exactly where the lamp is (so shadow rays to the lamp are not blocked by the ceiling).
inline SceneDescription cornellBoxWithoutBlocks(Rgb lampRadiance, float floorAlbedo) {
  SceneDescription scene;
  const float s = 0.001f;
  auto P = [&](float x, float y, float z) { return Vec3(x * s, y * s, z * s); };
  const uint32_t white = addMaterial(scene, diffuse(Rgb(0.738f, 0.736f, 0.735f)));
  const uint32_t floorMaterial = addMaterial(scene, diffuse(Rgb(floorAlbedo)));
  const uint32_t red = addMaterial(scene, diffuse(Rgb(0.472f, 0.047f, 0.049f)));
  const uint32_t green = addMaterial(scene, diffuse(Rgb(0.088f, 0.398f, 0.085f)));
  const uint32_t lamp = addMaterial(scene, diffuse(Rgb(0.78f), lampRadiance));
  addQuad(scene, P(552.8f, 0, 0), P(0, 0, 0), P(0, 0, 559.2f), P(549.6f, 0, 559.2f), floorMaterial, "floor");
  addQuad(scene, P(549.6f, 0, 559.2f), P(0, 0, 559.2f), P(0, 548.8f, 559.2f), P(556, 548.8f, 559.2f), white, "back");
  addQuad(scene, P(0, 0, 559.2f), P(0, 0, 0), P(0, 548.8f, 0), P(0, 548.8f, 559.2f), green, "right");
  addQuad(scene, P(552.8f, 0, 0), P(549.6f, 0, 559.2f), P(556, 548.8f, 559.2f), P(556, 548.8f, 0), red, "left");
  // Ceiling (facing down) as four rectangles around the lamp's hole x in [213, 343], z in [227, 332].
  const float y = 548.8f;
  auto ceiling = [&](float x0, float z0, float x1, float z1) {
    addQuad(scene, P(x1, y, z0), P(x1, y, z1), P(x0, y, z1), P(x0, y, z0), white, "ceiling");
  };
  ceiling(0, 0, 556, 227);
  ceiling(0, 332, 556, 559.2f);
  ceiling(0, 227, 213, 332);
  ceiling(343, 227, 556, 332);
  addQuad(scene, P(343, y, 227), P(343, y, 332), P(213, y, 332), P(213, y, 227), lamp, "lamp");
  return scene;
}

// Mean of one beauty channel over all pixels.
inline double meanChannel(const RenderedImage& image, int channel) {
  const ImageLayer* beauty = image.findLayer("");
  double sum = 0;
  const size_t pixels = size_t(image.width) * size_t(image.height);
  for (size_t p = 0; p < pixels; ++p) sum += beauty->pixels[4 * p + size_t(channel)];
  return sum / double(pixels);
}

}  // namespace twopass::test
