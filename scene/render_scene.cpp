// RenderScene: the SceneDescription behind an Embree 3 BVH, plus the per-triangle data
// (unit normal, area) and the surface queries both passes use at every hit.
#include "scene/render_scene.h"

#include <embree3/rtcore.h>

#include <bit>
#include <cstring>
#include <mutex>
#include <string>

#include "core/error.h"
#include "scene/texture_lookup.h"

namespace twopass {

namespace {

const char* embreeErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error";
}

// Checks the description is self-consistent before handing raw buffers to Embree: a bad
// index would otherwise read out of bounds inside the BVH builder.
void validate(const SceneDescription& description) {
  const TriangleGeometry& g = description.geometry;
  const size_t triangles = g.triangleCount();
  if (triangles == 0) throw InputError("scene has no triangles to render");
  if (g.indices.size() != 3 * triangles)
    throw InputError("scene geometry: " + std::to_string(g.indices.size()) + " vertex indices for " +
                     std::to_string(triangles) + " triangles");
  for (uint32_t index : g.indices)
    if (index >= g.positions.size())
      throw InputError("scene geometry: vertex index " + std::to_string(index) + " out of range (" +
                       std::to_string(g.positions.size()) + " vertices)");
  if (!g.normals.empty() && g.normals.size() != g.positions.size())
    throw InputError("scene geometry: per-vertex normal count differs from the vertex count");
  if (!g.uvs.empty() && g.uvs.size() != g.positions.size())
    throw InputError("scene geometry: per-vertex UV count differs from the vertex count");
  for (size_t t = 0; t < triangles; ++t)
    if (g.materialIds[t] >= description.materials.size())
      throw InputError("scene geometry: triangle " + std::to_string(t) + " uses material " +
                       std::to_string(g.materialIds[t]) + " of " + std::to_string(description.materials.size()));
  for (const Material& m : description.materials)
    if (m.baseColorTexture >= int(description.textures.size()))
      throw InputError("material '" + m.name + "': base colour texture " + std::to_string(m.baseColorTexture) +
                       " does not exist");
  for (const Vec3& p : g.positions)
    if (!isFinite(p)) throw InputError("scene geometry: a vertex position is not finite");
}

}  // namespace

struct RenderScene::EmbreeState {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Embree reports errors through a callback that may run on any thread; we record the
  // first one and throw from our own code (throwing through Embree's C frames is unsafe).
  std::mutex errorMutex;
  std::string firstError;

  static void onError(void* self, RTCError code, const char* message) {
    auto* state = static_cast<EmbreeState*>(self);
    std::lock_guard lock(state->errorMutex);
    if (state->firstError.empty())
      state->firstError = std::string("Embree: ") + embreeErrorName(code) + (message ? std::string(": ") + message : "");
  }

  void throwIfFailed(const char* step) {
    std::lock_guard lock(errorMutex);
    if (!firstError.empty()) throw SystemError(firstError + " (while " + step + ")");
  }

  ~EmbreeState() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RenderScene::RenderScene(SceneDescription description)
    : description_(std::move(description)), embree_(std::make_unique<EmbreeState>()) {
  validate(description_);
  const TriangleGeometry& g = description_.geometry;
  const size_t triangles = g.triangleCount();

  triangleNormals_.resize(triangles);
  triangleAreas_.resize(triangles);
  for (size_t t = 0; t < triangles; ++t) {
    const Vec3 p0 = g.positions[g.indices[3 * t]];
    const Vec3 p1 = g.positions[g.indices[3 * t + 1]];
    const Vec3 p2 = g.positions[g.indices[3 * t + 2]];
    // Double precision: long thin triangles far from the origin lose the cross product in float.
    const double ax = double(p1.x) - p0.x, ay = double(p1.y) - p0.y, az = double(p1.z) - p0.z;
    const double bx = double(p2.x) - p0.x, by = double(p2.y) - p0.y, bz = double(p2.z) - p0.z;
    const double nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    triangleAreas_[t] = float(0.5 * len);
    triangleNormals_[t] = len > 0 ? Vec3(float(nx / len), float(ny / len), float(nz / len)) : Vec3(0, 0, 1);
  }
  bounds_ = description_.bounds();

  EmbreeState& e = *embree_;
  e.device = rtcNewDevice(nullptr);
  if (!e.device)
    throw SystemError(std::string("Embree: cannot create a device: ") + embreeErrorName(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(e.device, &EmbreeState::onError, &e);

  e.scene = rtcNewScene(e.device);
  e.throwIfFailed("creating the scene");
  rtcSetSceneFlags(e.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_HIGH);

  RTCGeometry geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  e.throwIfFailed("creating the triangle geometry");
  rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
  // Embree-allocated buffers carry the tail padding its SIMD loads need.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float), g.positions.size()));
  auto* indices = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangles));
  if (!vertices || !indices) {
    rtcReleaseGeometry(geometry);
    e.throwIfFailed("allocating geometry buffers");
    throw SystemError("Embree: cannot allocate geometry buffers");
  }
  for (size_t v = 0; v < g.positions.size(); ++v) {
    vertices[3 * v] = g.positions[v].x;
    vertices[3 * v + 1] = g.positions[v].y;
    vertices[3 * v + 2] = g.positions[v].z;
  }
  std::memcpy(indices, g.indices.data(), g.indices.size() * sizeof(uint32_t));
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(e.scene, geometry, 0);
  rtcReleaseGeometry(geometry);  // the scene holds its own reference
  rtcCommitScene(e.scene);
  e.throwIfFailed("building the BVH");
}

RenderScene::~RenderScene() = default;

namespace {

RTCRay toEmbreeRay(const Ray& ray) {
  RTCRay r;
  r.org_x = ray.origin.x;
  r.org_y = ray.origin.y;
  r.org_z = ray.origin.z;
  r.tnear = 0.0f;
  r.dir_x = ray.direction.x;
  r.dir_y = ray.direction.y;
  r.dir_z = ray.direction.z;
  r.time = 0.0f;
  r.tfar = ray.tMax;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
  return r;
}

}  // namespace

std::optional<Hit> RenderScene::intersect(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayHit;
  rayHit.ray = toEmbreeRay(ray);
  rayHit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayHit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rayHit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(embree_->scene, &context, &rayHit);
  if (rayHit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  Hit hit;
  hit.t = rayHit.ray.tfar;
  hit.triangle = rayHit.hit.primID;
  hit.b1 = rayHit.hit.u;
  hit.b2 = rayHit.hit.v;
  return hit;
}

bool RenderScene::occluded(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r = toEmbreeRay(ray);
  rtcOccluded1(embree_->scene, &context, &r);
  return r.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

SurfacePoint RenderScene::surfacePoint(const Ray& ray, const Hit& hit) const {
  const TriangleGeometry& g = description_.geometry;
  const uint32_t t = hit.triangle;
  const uint32_t i0 = g.indices[3 * t], i1 = g.indices[3 * t + 1], i2 = g.indices[3 * t + 2];
  const float b0 = 1.0f - hit.b1 - hit.b2;

  SurfacePoint point;
  point.triangle = t;
  point.material = g.materialIds[t];
  // Barycentric interpolation is more precise than origin + t * direction for long rays.
  point.position = g.positions[i0] * b0 + g.positions[i1] * hit.b1 + g.positions[i2] * hit.b2;
  point.geometricNormal = triangleNormals_[t];
  point.frontFace = dot(ray.direction, point.geometricNormal) < 0.0f;
  point.shadingNormal = point.geometricNormal;
  if (!g.normals.empty()) {
    const Vec3 n = g.normals[i0] * b0 + g.normals[i1] * hit.b1 + g.normals[i2] * hit.b2;
    const float len = length(n);
    if (len > 1e-12f && std::isfinite(len)) {
      point.shadingNormal = n / len;
      // Vertex normals that disagree with the winding would make front and back swap.
      if (dot(point.shadingNormal, point.geometricNormal) < 0.0f) point.shadingNormal = -point.shadingNormal;
    }
  }
  if (!g.uvs.empty()) point.uv = g.uvs[i0] * b0 + g.uvs[i1] * hit.b1 + g.uvs[i2] * hit.b2;
  return point;
}

Rgb RenderScene::baseColor(const SurfacePoint& point) const {
  const Material& m = description_.materials[point.material];
  if (m.baseColorTexture < 0) return m.baseColor;
  return m.baseColor * lookupTexture(description_.textures[size_t(m.baseColorTexture)], point.uv);
}

const Material& RenderScene::material(uint32_t triangle) const {
  return description_.materials[description_.geometry.materialIds[triangle]];
}

Vec3 RenderScene::triangleNormal(uint32_t triangle) const { return triangleNormals_[triangle]; }

float RenderScene::triangleArea(uint32_t triangle) const { return triangleAreas_[triangle]; }

Vec3 RenderScene::sampleTrianglePoint(uint32_t triangle, Vec2 u, float* b1, float* b2) const {
  // Heitz 2019, "A Low-Distortion Map Between Triangle and Square": area-preserving and
  // keeps the stratification of (u.x, u.y) better than the square-root warp.
  float w0, w1;
  if (u.y > u.x) {
    w0 = 0.5f * u.x;
    w1 = u.y - w0;
  } else {
    w1 = 0.5f * u.y;
    w0 = u.x - w1;
  }
  const float w2 = std::max(0.0f, 1.0f - w0 - w1);
  const TriangleGeometry& g = description_.geometry;
  const Vec3 p0 = g.positions[g.indices[3 * triangle]];
  const Vec3 p1 = g.positions[g.indices[3 * triangle + 1]];
  const Vec3 p2 = g.positions[g.indices[3 * triangle + 2]];
  if (b1) *b1 = w1;
  if (b2) *b2 = w2;
  return p0 * w0 + p1 * w1 + p2 * w2;
}

Vec3 RenderScene::spawnRayOrigin(const SurfacePoint& point, Vec3 direction) const {
  const TriangleGeometry& g = description_.geometry;
  const uint32_t t = point.triangle;
  const Vec3 centroid =
      (g.positions[g.indices[3 * t]] + g.positions[g.indices[3 * t + 1]] + g.positions[g.indices[3 * t + 2]]) / 3.0f;
  const Vec3 inward = centroid - point.position;
  const float distance = length(inward);
  Vec3 origin = point.position;
  if (distance > 0.0f && std::isfinite(distance)) {
    // A plain float step along the plane, 16 ULPs of the largest coordinate: per-axis ULP
    // steps (as in offsetRayOrigin) would not stay in the plane, since each axis has its
    // own spacing, and could undo the normal offset below.
    const float magnitude = std::max({std::fabs(origin.x), std::fabs(origin.y), std::fabs(origin.z), 1.0f / 32.0f});
    const float ulp = std::nextafter(magnitude, kInfinity) - magnitude;
    origin += inward * (std::min(16.0f * ulp, 0.5f * distance) / distance);
  }
  return offsetRayOrigin(origin, point.geometricNormal, direction);
}

Vec3 offsetRayOrigin(Vec3 position, Vec3 geometricNormal, Vec3 direction) {
  // kOrigin and kFloatScale are Wächter & Binder's: below kOrigin the float spacing is too
  // fine for an integer ULP step to clear the surface, so a small fixed offset is used. Their
  // kIntScale (256 ULPs) suits hit points transformed from object space; ours come from
  // world-space barycentric interpolation (error a few ULPs), and 256 ULPs is 25 cm at 1e4 m.
  // Measured on tilted quads at 1 m to 1e5 m with grazing rays: 8 still self-intersects
  // (normal components round down to 1 ULP), 16 never did; 32 keeps a margin.
  constexpr float kOrigin = 1.0f / 32.0f;
  constexpr float kFloatScale = 1.0f / 65536.0f;
  constexpr float kIntScale = 32.0f;
  const Vec3 n = dot(geometricNormal, direction) < 0.0f ? -geometricNormal : geometricNormal;
  Vec3 result;
  for (int axis = 0; axis < 3; ++axis) {
    const float p = position[axis];
    const int32_t step = int32_t(kIntScale * n[axis]);
    const int32_t bits = std::bit_cast<int32_t>(p);
    const float stepped = std::bit_cast<float>(bits + (p < 0.0f ? -step : step));
    result[axis] = std::fabs(p) < kOrigin ? p + kFloatScale * n[axis] : stepped;
  }
  return result;
}

}  // namespace twopass
