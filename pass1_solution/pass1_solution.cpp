#include "pass1_solution/pass1_solution.h"


#include <algorithm>
#include <cstring>
#include <limits>

#include "core/rng.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

// Local (s, t) of patch parameters uv inside element e.
Vec2 localCoordinates(const SurfaceElement& e, Vec2 uv) {
  const Vec2 d = uv - e.o;
  const float det = e.e1.x * e.e2.y - e.e1.y * e.e2.x;
  return {(d.x * e.e2.y - d.y * e.e2.x) / det, (e.e1.x * d.y - e.e1.y * d.x) / det};
}

}  // namespace

ElementId Pass1Solution::leafAt(uint32_t triangle, float b1, float b2, bool frontFace) const {
  const uint32_t patch = hierarchy.patchOfTriangle(triangle);
  if (patch == kNoIndex || !hierarchy.patches()[patch].diffuse) return {};
  const uint32_t root = hierarchy.rootOf(patch, !frontFace);
  if (root == kNoIndex) return {};
  return ElementId::make(ElementKind::Surface,
                         hierarchy.leafContaining(root, hierarchy.patchParameters(triangle, b1, b2)));
}

Rgb Pass1Solution::radiosityOf(ElementId element) const {
  return element.valid() && element.kind() == ElementKind::Surface ? radiosity[element.index()] : Rgb(0.0f);
}

Rgb Pass1Solution::emittedRadiosityOf(ElementId element) const {
  if (!element.valid() || element.kind() != ElementKind::Surface) return Rgb(0.0f);
  const SurfaceElement& e = hierarchy.elements()[element.index()];
  const Patch& p = hierarchy.patches()[e.patch];
  return e.backSide ? p.backExitance : p.frontExitance;
}

Rgb Pass1Solution::reflectedRadiosityOf(ElementId element) const {
  return max(radiosityOf(element) - emittedRadiosityOf(element), Rgb(0.0f));
}

Rgb Pass1Solution::unshotRadiosityOf(ElementId element) const {
  return element.valid() && element.kind() == ElementKind::Surface && element.index() < unshotRadiosity.size()
             ? unshotRadiosity[element.index()]
             : Rgb(0.0f);
}

double Pass1Solution::missingLightRatio() const {
  if (unshotRadiosity.empty()) return 0.0;
  double unshot = 0, unshotReflected = 0, reflected = 0;
  for (uint32_t i = 0; i < hierarchy.elements().size(); ++i) {
    const SurfaceElement& e = hierarchy.elements()[i];
    if (!e.isLeaf()) continue;
    const ElementId id = ElementId::make(ElementKind::Surface, i);
    const double u = double(e.area) * luminance(unshotRadiosity[i]);
    unshot += u;
    unshotReflected += u * luminance(hierarchy.patches()[e.patch].albedo);
    reflected += double(e.area) * luminance(reflectedRadiosityOf(id));
  }
  if (!(unshot > 0)) return 0.0;
  if (!(reflected > 0)) return std::numeric_limits<double>::infinity();  // nothing shot yet
  const double decay = std::min(unshotReflected / unshot, kMaxMissingDecay);
  return unshot * decay / (1.0 - decay) / reflected;
}

Rgb Pass1Solution::irradianceOf(ElementId element) const {
  return element.valid() && element.kind() == ElementKind::Surface ? irradiance[element.index()] : Rgb(0.0f);
}

ElementId Pass1Solution::parentOf(ElementId id) const {
  if (!id.valid()) return {};
  if (id.kind() == ElementKind::Surface) {
    const SurfaceElement& e = hierarchy.elements()[id.index()];
    if (e.parent != kNoIndex) return ElementId::make(ElementKind::Surface, e.parent);
    const uint32_t c = hierarchy.clusterOfPatch(e.patch);
    return c != kNoIndex ? ElementId::make(ElementKind::Cluster, c) : ElementId{};
  }
  if (id.kind() == ElementKind::Cluster) {
    const uint32_t p = hierarchy.clusters()[id.index()].parent;
    return p != kNoIndex ? ElementId::make(ElementKind::Cluster, p) : ElementId{};
  }
  if (id.kind() == ElementKind::Volume && id.index() < volumes.size()) {
    const uint32_t p = volumes.elements()[id.index()].parent;
    return p != kNoIndex ? ElementId::make(ElementKind::Volume, p) : ElementId{};
  }
  return {};
}

void Pass1Solution::linksArriving(ElementId leaf, std::vector<LinkView>& out) const {
  out.clear();
  // Back sides do not receive through clusters: stop at the element root.
  const bool backSide = leaf.valid() && leaf.kind() == ElementKind::Surface &&
                        hierarchy.elements()[leaf.index()].backSide;
  for (ElementId id = leaf; id.valid(); id = parentOf(id)) {
    if (backSide && id.kind() == ElementKind::Cluster) break;
    for (const Link& l : links.arrivingAt(id)) out.push_back({&l, id});
  }
}

float Pass1Solution::sourceArea(ElementId source) const {
  if (!source.valid()) return 0;
  if (source.kind() == ElementKind::Surface) return hierarchy.elements()[source.index()].area;
  if (source.kind() == ElementKind::Cluster) return hierarchy.clusters()[source.index()].area;
  return 0;
}

Vec3 Pass1Solution::sampleSourcePoint(ElementId source, Vec2 u, Vec3* normal, float* pdfArea) const {
  auto onElement = [&](uint32_t e, Vec2 st) {
    const bool isQuad = hierarchy.patches()[hierarchy.elements()[e].patch].isQuad;
    if (!isQuad && st.x + st.y > 1.0f) st = {1.0f - st.x, 1.0f - st.y};
    return hierarchy.elementPoint(e, st);
  };
  if (source.kind() == ElementKind::Surface) {
    const uint32_t e = source.index();
    if (normal) *normal = hierarchy.elementNormal(e);
    if (pdfArea) *pdfArea = 1.0f / hierarchy.elements()[e].area;
    return onElement(e, u);
  }
  if (source.kind() == ElementKind::Cluster) {
    const Cluster& c = hierarchy.clusters()[source.index()];
    const double lo = clusterAreaPrefix_[c.firstPatch], hi = clusterAreaPrefix_[c.firstPatch + c.patchCount];
    const double target = lo + double(u.x) * (hi - lo);
    auto it = std::upper_bound(clusterAreaPrefix_.begin() + c.firstPatch + 1,
                               clusterAreaPrefix_.begin() + c.firstPatch + c.patchCount, target);
    const size_t slot = size_t(it - clusterAreaPrefix_.begin()) - 1;
    const double width = clusterAreaPrefix_[slot + 1] - clusterAreaPrefix_[slot];
    const float ux = width > 0 ? float(std::clamp((target - clusterAreaPrefix_[slot]) / width, 0.0, 0.99999994)) : 0.5f;
    const uint32_t patch = hierarchy.clusterPatchOrder()[slot];
    if (normal) *normal = hierarchy.patches()[patch].normal;
    if (pdfArea) *pdfArea = 1.0f / c.area;
    return onElement(patch, {ux, u.y});
  }
  if (pdfArea) *pdfArea = 0;
  return Vec3(0.0f);
}

size_t Pass1Solution::leafCount() const {
  size_t n = 0;
  for (const SurfaceElement& e : hierarchy.elements()) n += e.isLeaf() && hierarchy.patches()[e.patch].diffuse;
  return n;
}

size_t Pass1Solution::bytesUsed() const {
  return hierarchy.bytesUsed() + (radiosity.capacity() + irradiance.capacity()) * sizeof(Rgb) + links.bytesUsed() +
         clusterAreaPrefix_.capacity() * sizeof(double) + corners_.bytesUsed() + volumes.bytesUsed() +
         volumePower.capacity() * sizeof(Rgb);
}

Rgb Pass1Solution::inScatteredRadiance(uint32_t volumeElement) const {
  float volume = volumes.elements()[volumeElement].volume();
  if (volumeElement < volumeOpenShare.size()) volume *= volumeOpenShare[volumeElement];
  return volume > 0 ? volumePower[volumeElement] * (0.25f * kInvPi / volume) : Rgb(0.0f);
}

Rgb Pass1Solution::inScatteredRadiance(uint32_t volumeElement, Vec3 towards) const {
  const Rgb isotropic = inScatteredRadiance(volumeElement);
  if (volumeElement >= volumeFlow.size()) return isotropic;
  const Vec3 flow = volumeFlow[volumeElement];
  const float flowLength = length(flow);
  const float g = volumes.asymmetryOf(volumes.elements()[volumeElement].medium) * std::min(flowLength, 1.0f);
  if (!(flowLength > 1e-6f) || g == 0.0f) return isotropic;
  const float cosine = dot(flow, towards) / flowLength;
  const float denominator = 1.0f + g * g - 2.0f * g * cosine;
  // Henyey-Greenstein over 1 / (4 pi): the isotropic value's factor.
  return isotropic * ((1.0f - g * g) / (denominator * std::sqrt(denominator)));
}

void Pass1Solution::prepareQueries() {
  const auto& order = hierarchy.clusterPatchOrder();
  clusterAreaPrefix_.assign(order.size() + 1, 0.0);
  for (size_t i = 0; i < order.size(); ++i)
    clusterAreaPrefix_[i + 1] = clusterAreaPrefix_[i] + hierarchy.patches()[order[i]].area;
}

void Pass1Solution::buildCornerValues() { corners_ = computeCornerValues(); }

Rgb Pass1Solution::smoothValue(const CornerValues& corners, ElementId leaf, uint32_t triangle, float b1, float b2,
                               bool wantIrradiance) const {
  // A table built before later refinement has no slot for the new leaves: fall back to flat.
  if (!leaf.valid() || leaf.index() >= corners.offset.size() || corners.offset[leaf.index()] == kNoIndex)
    return wantIrradiance ? irradianceOf(leaf) : reflectedRadiosityOf(leaf);
  const std::vector<Rgb>& values = wantIrradiance ? corners.irradiance : corners.radiosity;
  const SurfaceElement& e = hierarchy.elements()[leaf.index()];
  const Vec2 st = localCoordinates(e, hierarchy.patchParameters(triangle, b1, b2));
  return interpolateCorners(&values[corners.offset[leaf.index()]], hierarchy.patches()[e.patch].isQuad, st);
}

Rgb Pass1Solution::smoothReflectedRadiosity(uint32_t triangle, float b1, float b2, bool frontFace) const {
  return smoothValue(corners_, leafAt(triangle, b1, b2, frontFace), triangle, b1, b2, false);
}

Rgb Pass1Solution::smoothIrradiance(uint32_t triangle, float b1, float b2, bool frontFace) const {
  return smoothValue(corners_, leafAt(triangle, b1, b2, frontFace), triangle, b1, b2, true);
}

Rgb Pass1Solution::smoothReflectedRadiosity(const CornerValues& corners, uint32_t triangle, float b1, float b2,
                                            bool frontFace) const {
  return smoothValue(corners, leafAt(triangle, b1, b2, frontFace), triangle, b1, b2, false);
}

Rgb Pass1Solution::smoothIrradiance(const CornerValues& corners, uint32_t triangle, float b1, float b2,
                                    bool frontFace) const {
  return smoothValue(corners, leafAt(triangle, b1, b2, frontFace), triangle, b1, b2, true);
}

namespace {

// Folds `bytes` into the hash `h`, eight at a time.
void hashBytes(uint64_t& h, const void* data, size_t bytes) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = mix64(h ^ w);
  }
  uint64_t tail = bytes;
  for (; i < bytes; ++i) tail = (tail << 8) | p[i];
  h = mix64(h ^ tail);
}

}  // namespace

uint64_t hashSolution(const Pass1Solution& solution) {
  uint64_t h = solution.sceneHash ^ 0x7032'736f'6c75'7469ull;
  auto add = [&](const void* data, size_t bytes) { hashBytes(h, data, bytes); };
  add(solution.radiosity.data(), solution.radiosity.size() * sizeof(Rgb));
  add(solution.irradiance.data(), solution.irradiance.size() * sizeof(Rgb));
  add(solution.unshotRadiosity.data(), solution.unshotRadiosity.size() * sizeof(Rgb));
  for (const Link& link : solution.links.all()) {  // field by field: a Link has padding
    const uint32_t ends[4] = {link.receiver.bits, link.source.bits, link.hits, link.flags};
    add(ends, sizeof ends);
    add(&link.power, sizeof link.power);
  }
  // Only when there are any: a scene without media keeps the hash it had before volume elements.
  if (!solution.volumePower.empty()) add(solution.volumePower.data(), solution.volumePower.size() * sizeof(Rgb));
  return h;
}

uint64_t hashSceneForPass1(const RenderScene& scene) {
  const SceneDescription& d = scene.description();
  uint64_t h = 0x7477'6f70'6173'7332ull;
  auto add = [&](const void* data, size_t bytes) { hashBytes(h, data, bytes); };
  // Each array with its length first, so that bytes moved from one array to the next (a
  // vertex's normal dropped and a uv added) still change the hash.
  auto addArray = [&](const auto& values) {
    const uint64_t n = values.size();
    add(&n, sizeof n);
    add(values.data(), values.size() * sizeof(values[0]));
  };
  const TriangleGeometry& g = d.geometry;
  addArray(g.positions);
  addArray(g.normals);  // shading normals: mirrors and glass reflect and refract about them
  addArray(g.indices);
  addArray(g.materialIds);
  addArray(g.uvs);
  for (const Material& m : d.materials) {
    const float values[] = {float(m.kind),     m.baseColor.x,         m.baseColor.y, m.baseColor.z,
                            float(m.baseColorTexture), float(m.baseColorTexCoord), m.emission.x,
                            m.emission.y,      m.emission.z,          m.ior,         float(m.doubleSided)};
    add(values, sizeof values);
    add(&m.interiorMedium, sizeof m.interiorMedium);
  }
  for (const Texture& t : d.textures) {
    const int dims[5] = {t.width, t.height, int(t.wrapS), int(t.wrapT), int(t.nearest)};
    add(dims, sizeof dims);
    addArray(t.rgb);
  }
  for (const PunctualLight& l : d.lights) {
    const float values[] = {float(l.kind), l.position.x, l.position.y, l.position.z, l.direction.x, l.direction.y,
                            l.direction.z, l.intensity.x, l.intensity.y, l.intensity.z, l.innerConeAngle,
                            l.outerConeAngle};
    add(values, sizeof values);
  }
  // Media: pass 1 treats them as vacuum today, but the hash also tells a batch's frames of
  // one scene from another's (render_frames.h), and the path tracer renders them.
  for (const HomogeneousMedium& m : d.media) {
    const float values[] = {m.sigmaA.x, m.sigmaA.y, m.sigmaA.z, m.sigmaS.x, m.sigmaS.y, m.sigmaS.z, m.g};
    add(values, sizeof values);
  }
  const uint64_t counts[4] = {d.materials.size(), d.textures.size(), d.lights.size(), d.media.size()};
  add(counts, sizeof counts);
  add(&d.sceneMedium, sizeof d.sceneMedium);
  return h;
}

}  // namespace twopass
