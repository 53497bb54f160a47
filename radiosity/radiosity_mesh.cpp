#include "radiosity/radiosity_mesh.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/error.h"
#include "radiosity/radiosity_settings.h"

namespace twopass {
namespace {

// Elements of rows before row j of an n-subdivided triangle: row j holds n - j upright and
// n - j - 1 inverted elements.
uint32_t rowOffset(uint32_t n, uint32_t j) { return j * (2 * n - j); }

// The point k/n along the edge a-b, computed from the edge's lexicographically smaller end so
// that both triangles sharing the edge get bit-identical points.
Vec3 edgePoint(Vec3 a, Vec3 b, uint32_t k, uint32_t n) {
  const auto less = [](Vec3 p, Vec3 q) {
    return p.x != q.x ? p.x < q.x : p.y != q.y ? p.y < q.y : p.z < q.z;
  };
  if (less(b, a)) {
    std::swap(a, b);
    k = n - k;
  }
  if (k == 0) return a;
  if (k == n) return b;
  return a + (b - a) * (float(k) / float(n));
}

}  // namespace

// Welds subdivision points on triangle edges: same position bits, material and plane.
struct VertexWelder {
  struct Key {
    uint32_t x, y, z, material;
    int32_t nx, ny, nz;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = 1469598103934665603ull;
      for (uint32_t v : {k.x, k.y, k.z, k.material, uint32_t(k.nx), uint32_t(k.ny), uint32_t(k.nz)})
        h = (h ^ v) * 1099511628211ull;
      return size_t(h);
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> ids;
};

float defaultElementSize(const RenderScene& scene) {
  return length(scene.bounds().diagonal()) / RadiositySettings::kDiagonalsPerElement;
}

RadiosityMesh::RadiosityMesh(const RenderScene& scene, float elementSize, uint64_t maxElements)
    : elementSize_(elementSize) {
  if (!(elementSize > 0) || !std::isfinite(elementSize))
    throw InputError("radiosity: element size must be a positive number of metres, not " +
                     std::to_string(elementSize));
  const SceneDescription& d = scene.description();
  const size_t triangles = scene.triangleCount();
  subdivisions_.assign(triangles, 0);
  firstElement_.assign(triangles, 0);
  uint64_t total = 0;
  for (uint32_t t = 0; t < triangles; ++t) {
    if (scene.material(t).isIndexMatchedBoundary()) continue;
    const uint32_t* idx = &d.geometry.indices[3 * size_t(t)];
    const Vec3 p0 = d.geometry.positions[idx[0]], p1 = d.geometry.positions[idx[1]], p2 = d.geometry.positions[idx[2]];
    const float longest = std::max({length(p1 - p0), length(p2 - p1), length(p0 - p2)});
    const double n = std::max(1.0, std::ceil(double(longest) / double(elementSize)));
    total += uint64_t(n * n);
    if (n > 65535 || total > maxElements)
      throw InputError("radiosity: element size " + std::to_string(elementSize) + " m gives more than " +
                       std::to_string(maxElements) + " elements (triangle " + std::to_string(t) +
                       " and before): choose a larger --element-size");
    subdivisions_[t] = uint32_t(n);
  }
  elements_.reserve(total);
  VertexWelder welder;
  for (uint32_t t = 0; t < triangles; ++t)
    if (subdivisions_[t] > 0) addTriangle(scene, t, subdivisions_[t], welder);
}

void RadiosityMesh::addTriangle(const RenderScene& scene, uint32_t t, uint32_t n, VertexWelder& welder) {
  const SceneDescription& d = scene.description();
  const uint32_t* idx = &d.geometry.indices[3 * size_t(t)];
  const Vec3 p[3] = {d.geometry.positions[idx[0]], d.geometry.positions[idx[1]], d.geometry.positions[idx[2]]};
  const Vec3 normal = scene.triangleNormal(t);
  const uint32_t materialId = d.geometry.materialIds[t];
  const Material& material = d.materials[materialId];
  const auto quantized = [](float c) { return int32_t(std::lround(c * 1e4f)); };

  // Grid point (i, j) = p0 + i/n (p1 - p0) + j/n (p2 - p0), i + j <= n.
  std::vector<uint32_t> grid;
  grid.reserve(size_t(n + 1) * (n + 2) / 2);
  for (uint32_t j = 0; j <= n; ++j) {
    for (uint32_t i = 0; i + j <= n; ++i) {
      const bool onEdge = i == 0 || j == 0 || i + j == n;
      Vec3 position;
      if (j == 0) position = edgePoint(p[0], p[1], i, n);
      else if (i == 0) position = edgePoint(p[0], p[2], j, n);
      else if (i + j == n) position = edgePoint(p[1], p[2], j, n);
      else position = p[0] + (p[1] - p[0]) * (float(i) / float(n)) + (p[2] - p[0]) * (float(j) / float(n));
      uint32_t id = uint32_t(positions_.size());
      if (onEdge) {
        const VertexWelder::Key key{std::bit_cast<uint32_t>(position.x), std::bit_cast<uint32_t>(position.y),
                                    std::bit_cast<uint32_t>(position.z), materialId, quantized(normal.x),
                                    quantized(normal.y), quantized(normal.z)};
        const auto [it, inserted] = welder.ids.try_emplace(key, id);
        id = it->second;
        if (!inserted) {
          grid.push_back(id);
          continue;
        }
      }
      positions_.push_back(position);
      vertexNormals_.push_back(normal);
      grid.push_back(id);
    }
  }
  // Index of grid point (i, j): rows of n + 1 - j points.
  const auto at = [&](uint32_t i, uint32_t j) { return grid[j * (n + 1) - j * (j - 1) / 2 + i]; };

  const float area = scene.triangleArea(t) / float(n * n);
  const bool textured = material.baseColorTexture >= 0;
  const bool hasUv = !d.geometry.uvs.empty();
  const Vec2 uv[3] = {hasUv ? d.geometry.uvs[idx[0]] : Vec2{0, 0}, hasUv ? d.geometry.uvs[idx[1]] : Vec2{0, 0},
                      hasUv ? d.geometry.uvs[idx[2]] : Vec2{0, 0}};
  const Rgb emitted = material.emission * kPi;
  firstElement_[t] = uint32_t(elements_.size());
  const auto addElement = [&](uint32_t a, uint32_t b, uint32_t c, Vec2 ba, Vec2 bb, Vec2 bc) {
    RadiosityElement e;
    e.vertices[0] = a;
    e.vertices[1] = b;
    e.vertices[2] = c;
    e.triangle = t;
    e.area = area;
    e.normal = normal;
    e.albedo = material.baseColor;
    if (textured) {
      // The mean of a 4 x 4 grid of lookups over the element (barycentric midpoints).
      Rgb sum{0.0f};
      constexpr int kSide = 4;
      for (int sj = 0; sj < kSide; ++sj)
        for (int si = 0; si < kSide - sj; ++si) {
          for (int flip = 0; flip < (si + sj < kSide - 1 ? 2 : 1); ++flip) {
            const float u = (float(si) + (flip ? 2.0f : 1.0f) / 3.0f) / kSide;
            const float v = (float(sj) + (flip ? 2.0f : 1.0f) / 3.0f) / kSide;
            const Vec2 bary = ba + (bb - ba) * u + (bc - ba) * v;  // barycentrics (b1, b2) in the scene triangle
            SurfacePoint point;
            point.material = materialId;
            point.uv = uv[0] * (1 - bary.x - bary.y) + uv[1] * bary.x + uv[2] * bary.y;
            sum += scene.baseColor(point);
          }
        }
      e.albedo = sum / float(kSide * kSide);
    }
    e.exitance[0] = emitted;
    e.exitance[1] = material.doubleSided ? emitted : Rgb(0.0f);
    elements_.push_back(e);
  };
  const float step = 1.0f / float(n);
  for (uint32_t j = 0; j < n; ++j) {
    for (uint32_t i = 0; i + j < n; ++i)
      addElement(at(i, j), at(i + 1, j), at(i, j + 1), {i * step, j * step}, {(i + 1) * step, j * step},
                 {i * step, (j + 1) * step});
    for (uint32_t i = 0; i + j + 1 < n; ++i)
      addElement(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1), {(i + 1) * step, j * step},
                 {(i + 1) * step, (j + 1) * step}, {i * step, (j + 1) * step});
  }
}

MeshLocation RadiosityMesh::locate(uint32_t triangle, float b1, float b2) const {
  const uint32_t n = subdivisions_[triangle];
  const float u = std::clamp(b1, 0.0f, 1.0f) * float(n), v = std::clamp(b2, 0.0f, 1.0f) * float(n);
  uint32_t i = std::min(uint32_t(u), n - 1), j = std::min(uint32_t(v), n - 1);
  if (i + j > n - 1) {  // rounding past the long edge: back onto the last element of the row
    i = n - 1 - j;
  }
  const float fu = std::clamp(u - float(i), 0.0f, 1.0f), fv = std::clamp(v - float(j), 0.0f, 1.0f);
  MeshLocation location;
  const uint32_t row = firstElement_[triangle] + rowOffset(n, j);
  if (fu + fv <= 1.0f || i + j + 1 >= n) {
    location.element = row + i;
    location.weights[0] = std::max(0.0f, 1.0f - fu - fv);
    location.weights[1] = fu;
    location.weights[2] = fv;
    const float sum = location.weights[0] + location.weights[1] + location.weights[2];
    for (float& w : location.weights) w /= sum;
  } else {
    location.element = row + (n - j) + i;
    location.weights[0] = 1.0f - fv;
    location.weights[1] = fu + fv - 1.0f;
    location.weights[2] = 1.0f - fu;
  }
  return location;
}

size_t RadiosityMesh::bytes() const {
  return elements_.capacity() * sizeof(RadiosityElement) + positions_.capacity() * sizeof(Vec3) +
         vertexNormals_.capacity() * sizeof(Vec3) + subdivisions_.capacity() * sizeof(uint32_t) +
         firstElement_.capacity() * sizeof(uint32_t);
}

}  // namespace twopass
