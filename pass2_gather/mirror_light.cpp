#include "pass2_gather/mirror_light.h"

#include <algorithm>
#include <cmath>

#include "pass1_solution/specular_chain.h"

namespace twopass {

float MirrorChoice::probabilityOf(uint32_t mirrorPatch) const {
  for (int i = 0; i < count; ++i)
    if (patch[size_t(i)] == mirrorPatch) return probability[size_t(i)];
  return 0.0f;
}

MirrorLight::MirrorLight(const RenderScene& scene, const LightSampler& lights, const GatherMixture& mixture)
    : scene_(scene), lights_(lights), mixture_(mixture) {
  const std::vector<Patch>& patches = mixture_.solution().hierarchy.patches();
  planar_.assign(patches.size(), 0);
  for (uint32_t p = 0; p < patches.size(); ++p) planar_[p] = isExactlyPlanarMirror(scene_, patches[p]) ? 1 : 0;
  const std::span<const GatherMixture::SpecularEntry> all = mixture_.specularEntries();
  planarBefore_.resize(all.size() + 1);
  for (size_t k = 0; k < all.size(); ++k) {
    planarBefore_[k] = uint32_t(planarEntries_.size());
    if (planar_[all[k].patch]) planarEntries_.push_back(all[k]);
  }
  planarBefore_[all.size()] = uint32_t(planarEntries_.size());
}

void MirrorLight::choicesAt(const GatherSources& sources, float fullShare, MirrorChoice& out) const {
  out.count = 0;
  out.total = 0;
  float total = 0;
  for (int r = 0; r < sources.count; ++r) {
    const GatherSources::Receiver& receiver = sources.receivers[size_t(r)];
    const uint32_t begin = planarBefore_[receiver.specularFirst];
    const uint32_t end = planarBefore_[receiver.specularFirst + receiver.specularCount];
    for (uint32_t k = begin; k < end; ++k) {
      const GatherMixture::SpecularEntry& m = planarEntries_[k];
      int slot = 0;
      while (slot < out.count && out.patch[size_t(slot)] != m.patch) ++slot;
      if (slot == out.count) {
        if (out.count == MirrorChoice::kMaxMirrors) continue;  // the list defines the choice: still exact
        out.patch[size_t(out.count)] = m.patch;
        out.probability[size_t(out.count++)] = 0.0f;
      }
      const float p = receiver.probability * m.probability;
      out.probability[size_t(slot)] += p;
      total += p;
    }
  }
  if (!(total > 0)) {
    out.count = 0;
    return;
  }
  out.total = fullShare > 0 ? std::min(1.0f, total / fullShare) : 1.0f;
  for (int i = 0; i < out.count; ++i) out.probability[size_t(i)] *= out.total / total;
}

bool MirrorLight::clearlyOutside(uint32_t patch, Vec3 pointOnPlane) const {
  // The margin is far above the rounding of a ray's hit point on the patch, so a point the
  // ray test could still accept is never rejected here (images do not change).
  // (u, v) from the edges' Gram matrix: a few flops per proposal, no table per patch.
  constexpr float kMargin = 1e-4f;
  const Patch& p = mixture_.solution().hierarchy.patches()[patch];
  const float a = dot(p.edge1, p.edge1), b = dot(p.edge1, p.edge2), c = dot(p.edge2, p.edge2);
  const float det = a * c - b * b;
  if (!(det > 0.0f)) return false;  // degenerate patch: leave it to the ray test
  const Vec3 d = pointOnPlane - p.origin;
  const float du = dot(d, p.edge1), dv = dot(d, p.edge2);
  const float u = (c * du - b * dv) / det, v = (a * dv - b * du) / det;
  if (u < -kMargin || v < -kMargin) return true;
  return p.isQuad ? (u > 1.0f + kMargin || v > 1.0f + kMargin) : (u + v > 1.0f + kMargin);
}

Vec3 MirrorLight::mirrorImage(uint32_t mirrorPatch, Vec3 point) const {
  const Patch& p = mixture_.solution().hierarchy.patches()[mirrorPatch];
  return point - p.normal * (2.0f * dot(point - p.origin, p.normal));
}

std::optional<MirrorLightSample> MirrorLight::propose(const MirrorChoice& choice, Vec3 origin, float uMirror,
                                                      float uLight, Vec2 uPoint) const {
  if (choice.count == 0 || !(uMirror < choice.total)) return std::nullopt;
  int chosen = 0;
  float below = 0;
  while (chosen + 1 < choice.count && !(uMirror < below + choice.probability[size_t(chosen)]))
    below += choice.probability[size_t(chosen++)];
  MirrorLightSample s;
  s.patch = choice.patch[size_t(chosen)];
  const Patch& mirror = mixture_.solution().hierarchy.patches()[s.patch];
  const Vec3 image = mirrorImage(s.patch, origin);
  s.light = lights_.sampleDirect(image, uLight, uPoint);
  if (s.light.isDelta || !(s.light.pdf > 0.0f) || isBlack(s.light.radiance)) return std::nullopt;
  // The light must be in front of the mirror on the gathering point's side; then the segment
  // from the image to the light crosses the mirror's plane at m.
  const float sideOrigin = dot(origin - mirror.origin, mirror.normal);
  const float sideLight = dot(s.light.position - mirror.origin, mirror.normal);
  if (!(sideOrigin * sideLight > 0.0f)) return std::nullopt;
  const float t = std::fabs(sideOrigin) / (std::fabs(sideOrigin) + std::fabs(sideLight));
  s.mirrorPoint = image + (s.light.position - image) * t;
  if (clearlyOutside(s.patch, s.mirrorPoint)) return std::nullopt;  // the path misses the mirror
  const Vec3 toMirror = s.mirrorPoint - origin;
  s.mirrorDistance = length(toMirror);
  if (!(s.mirrorDistance > 0.0f)) return std::nullopt;
  s.direction = toMirror / s.mirrorDistance;
  s.pdf = choice.probability[size_t(chosen)] * s.light.pdf;
  return s;
}

uint32_t MirrorLight::planarMirrorPatch(const SurfacePoint& point) const {
  const uint32_t patch = mixture_.solution().hierarchy.patchOfTriangle(point.triangle);
  return patch != kNoIndex && planar_[patch] ? patch : kNoIndex;
}

Rgb MirrorLight::reflectanceIfVisible(const MirrorLightSample& sample, Vec3 origin, uint32_t* rays) const {
  const Ray toMirror{origin, sample.direction};
  ++*rays;
  const std::optional<Hit> hit = scene_.intersect(toMirror);
  if (!hit || !(std::fabs(hit->t - sample.mirrorDistance) <= 1e-3f * sample.mirrorDistance + 1e-6f))
    return Rgb(0.0f);
  const SurfacePoint onMirror = scene_.surfacePoint(toMirror, *hit);
  if (planarMirrorPatch(onMirror) != sample.patch) return Rgb(0.0f);
  DirectLightSample fromMirror = sample.light;
  const Vec3 toLight = sample.light.position - onMirror.position;
  fromMirror.distance = length(toLight);
  if (!(fromMirror.distance > 0.0f)) return Rgb(0.0f);
  fromMirror.direction = toLight / fromMirror.distance;
  ++*rays;
  if (scene_.occluded(shadowRayTowards(scene_, lights_, scene_.spawnRayOrigin(onMirror, fromMirror.direction),
                                       fromMirror)))
    return Rgb(0.0f);
  return scene_.baseColor(onMirror);
}

float MirrorLight::pdf(const MirrorChoice& choice, uint32_t mirrorPatch, Vec3 origin, uint32_t triangle,
                       Vec3 lightPoint) const {
  const float p = choice.probabilityOf(mirrorPatch);
  if (!(p > 0.0f)) return 0.0f;
  return p * lights_.pdfDirect(triangle, mirrorImage(mirrorPatch, origin), lightPoint);
}

}  // namespace twopass
