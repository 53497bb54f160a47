// The per-thread worker of pass 2: one camera path per sample. Mirror and glass are traced
// (Fresnel, as the path tracer); at every diffuse vertex direct light comes from next-event
// estimation with MIS against the gather mixture, and the path continues along a gather
// direction drawn from the link mixture (gather_mixture.h).
//
// Final mode: at the diffuse surface a gather ray hits, the path ends in that leaf's
// first-pass reflected radiosity / pi, unless the ray is short (hit distance, counted
// from the gathering point through any mirrors on the way, below shortRayFactor times
// the square root of the hit leaf's area: corners and contact, where the element average is
// least like the local value). A short ray's hit becomes a gathering point of its own
// (NEE + gather again), so the rule applies again there; Russian roulette and maxDepth bound
// the chain. Guided mode reads the first pass only in its roulette (which paths go on, and as
// the control variate of the light roulette ends, Pass2Settings::rouletteControlVariate):
// an unbiased path tracer.
//
// Through participating media (issue 24; gather_tracer_media.cpp): each segment of the camera
// path in a scattering medium, before the first gathering point, gets Pass2Settings::
// mediumPoints gathering points at stratified distances, each with next-event estimation (its
// single scattering) and one gather ray along a phase-function direction, traced after the
// camera path as a path of its own; the camera path goes on to the surface behind, attenuated
// by the segment's exact transmittance. Further segments: final reads pass 1 along them (the
// volume elements' in-scattered light, pass1_solution/volume_march.h, and the transmittance
// to what the ray reaches); guided samples free flights (unbiased) and makes a vertex of a
// collision. Shadow rays carry the transmittance of the media they cross.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "core/math.h"
#include "materials/bsdf.h"
#include "media/medium_stack.h"
#include "pass2_gather/gather_mixture.h"
#include "pass2_gather/glass_light.h"
#include "pass2_gather/mirror_light.h"
#include "pass2_gather/pass2_settings.h"
#include "scene/camera_rays.h"
#include "scene/light_sampler.h"
#include "scene/render_scene.h"
#include "scene/scene_media.h"

namespace twopass {

class PixelSampler;

struct GatherSample {
  Rgb radiance{0.0f};
  // radiance = direct + indirect. Direct: emitters seen from the camera (through mirrors
  // and glass) and light with one diffuse bounce (NEE at the first gathering point and the
  // emission its gather ray hits). Indirect: the rest.
  Rgb direct{0.0f};
  Rgb indirect{0.0f};
  Rgb firstPass{0.0f};  // pass-1 radiosity B / pi (emission included) at the first diffuse hit
  Rgb albedo{0.0f};     // base colour of the first diffuse hit, tinted by the specular chain
  Vec3 normal{0.0f};
  float depth = 0;
  bool hitSomething = false;
  uint32_t rays = 0;
};

class GatherTracer {
 public:
  static constexpr int kRouletteStartDepth = 3;
  // Guided roulette: a path expected to add at least this share of the pixel always goes on;
  // below, it survives in proportion, never with less than kMinimumSurvival (which bounds
  // the weight of light pass 1 did not see), nor below the throughput roulette's. Window 1 was
  // the most efficient on the kitchen.
  // Measured: bench/SPEED_ACCURACY.md, "GatherTracer::kRouletteWindow".
  static constexpr float kRouletteWindow = 1.0f;
  static constexpr float kMinimumSurvival = 0.1f;
  // Where pass 1 misses a share m of the light, reads continue into the unshot light with
  // probability min(1, kUnshotGain m): rarely enough to cost little near convergence, often
  // enough that the weight 1 / probability adds little noise (about m / kUnshotGain).
  static constexpr double kUnshotGain = 4.0;

  // All references must outlive the tracer; it is stateless and safe to share.
  GatherTracer(const RenderScene& scene, const LightSampler& lights, const GatherMixture& mixture,
               const PinholeCamera& camera, const Pass2Settings& settings);

  // Sample `sampleIndex` of pixel (x, y); random numbers keyed by (seed, pixel, sample).
  GatherSample trace(int x, int y, uint32_t sampleIndex) const {
    return media_.any() ? traceWith<true>(x, y, sampleIndex) : traceWith<false>(x, y, sampleIndex);
  }

  // The solid-angle pdf with which a gather at a diffuse point samples `direction`, given
  // the first hit of the ray (`hitLeaf` on the side facing the point, `distance`, |cos| at
  // the hit; an invalid leaf for a miss or a specular surface). Exposed for tests.
  float gatherPdf(const GatherSources& sources, float bsdfPdf, ElementId hitLeaf, float distance,
                  float absCosHit) const;

 private:
  // Where a path begins: the camera, or a gathering point in a medium whose gather ray is
  // traced after the camera path (its first ray, and the state of the path there).
  struct PathStart {
    Ray ray;
    Rgb throughput{1.0f};
    float previousPdf = 0;  // the gather direction's pdf (emission reached is MIS-weighted)
    Vec3 previousPosition;
    int depth = 0;
    int diffuseVertices = 0;  // gathering points before the ray
    bool afterSpecular = true;
    MediumStack media;
  };
  // Most gather paths from points in media that one camera sample waits to trace.
  static constexpr int kMaxPendingPaths = 32;
  struct TraceContext {
    TraceContext(GatherSample& sample, PixelSampler& pixelSampler, PathStart* pendingPaths)
        : out(sample), sampler(pixelSampler), pending(pendingPaths) {}
    GatherSample& out;
    PixelSampler& sampler;
    float pixelEstimate = 0;  // pass 1's radiance at the first diffuse hit (guided roulette)
    PathStart* pending;       // kMaxPendingPaths of them in a scene with media, else none
    int pendingCount = 0;
  };
  template <bool kMedia>
  GatherSample traceWith(int x, int y, uint32_t sampleIndex) const;
  template <bool kMedia>
  void tracePath(const PathStart& start, TraceContext& context) const;

  // Media (gather_tracer_media.cpp). The camera path's segment `inside` of `ray` in the
  // scattering medium `medium`, with the path's state before it in `base`: light scattered
  // towards the ray's origin at Pass2Settings::mediumPoints gathering points by next-event
  // estimation (returned, to be multiplied by base.throughput), and their gather paths queued
  // in `context`.
  Rgb gatherAlongSegment(const Ray& ray, MediumSegment inside, MediumIndex medium, const PathStart& base,
                         TraceContext& context) const;
  // Next-event estimation at `x` in `medium` towards wo: phase x transmittance x L x MIS weight
  // (against the gather at x: phase sampling, or with `links` the mixture of share `phaseShare`)
  // / p_L.
  Rgb mediumNextEvent(Vec3 x, Vec3 wo, MediumIndex medium, const MediumStack& media, Vec2 uChoices, Vec2 uLightPoint,
                      uint32_t* rays, const VolumeSources* links = nullptr, float phaseShare = 1.0f) const;
  // Guided, a collision at x: the link mixture of x's volume leaf (Pass2Settings::mediumPhaseShare
  // below 1; volume_mixture.h) or phase sampling alone. On success `ray` leaves x, `hit` is its
  // first hit, *weight = phase / pdf and *pdf the exact mixture pdf; false for a zero sample.
  bool sampleMediumGather(Vec3 x, Vec3 wo, MediumIndex medium, const VolumeSources& links, float phaseShare,
                          PixelSampler& sampler, Ray* ray, std::optional<Hit>* hit, float* weight, float* pdf,
                          uint32_t* rays) const;
  // The mixture's pdf of the direction towards a light sample from x (its first hit the light).
  float mediumGatherPdf(const VolumeSources& links, float phaseShare, MediumIndex medium, Vec3 x, Vec3 wo,
                        const DirectLightSample& light) const;

  // What a gather ray reaching an area light's sample point hits, as the link pdf sees it: the
  // emitter's leaf on the side facing the ray, invalid where links cannot aim (no reflected light).
  ElementId linkTargetOfLight(const DirectLightSample& light) const;

  // Pass 1's reflected radiance B_r / pi at a gather ray's hit on `target` (local coordinates
  // `leafSt` there, from targetAt): smooth or flat as final reads it; zero off diffuse surfaces
  // (mirror, glass) and outside the hierarchy.
  Rgb firstPassRadianceAt(ElementId target, Vec2 leafSt) const;
  // Final mode: whether a gather ray reaching `leaf` after `distance` (from the gathering
  // point, through any mirrors) is short, so that the path goes on instead of reading the
  // element (Pass2Settings::shortRayFactor); the roulette after the gather asks the same.
  bool isShortRay(ElementId leaf, float distance) const;
  // Final mode, pass 1 unfinished (Pass1Solution::unshotRadiosity): the radiance that the
  // light still to be shot would add at `point` towards wo, the missing part of what a read
  // of pass 1 there returns. M(y) = rho / pi * integral of (U(z) / pi + M(z)) cos: one
  // BSDF-sampled path whose diffuse vertices read pass 1's unshot radiosity U, through mirrors
  // and glass, with roulette by `throughput` (the path's up to `point`). No light sampling:
  // direct light and the light already shot are in pass 1's radiosity.
  Rgb unshotLight(const SurfacePoint& point, Vec3 wo, Rgb throughput, PixelSampler& sampler, uint32_t* rays) const;
  // Whether a targetAt result is an element of a diffuse patch (mirror / glass targets are not).
  bool onDiffusePatch(ElementId target) const { return mixture_.onDiffusePatch(target); }
  // Next-event estimation through one of `mirrors` (mirror_light.h), MIS-weighted against
  // the gather: f x reflectance x L x weight / pdf, to be multiplied by the throughput.
  Rgb lightThroughMirror(const Bsdf& bsdf, Vec3 wo, Vec3 origin, const GatherSources& sources,
                         const MirrorChoice& mirrors, PixelSampler& sampler, uint32_t* rays) const;
  // One gather direction of the mixture at `point`: BSDF sampling with the mixture's BSDF
  // share, else towards a link sample point. Returns false for a zero-valued sample (a link
  // sample whose point is hidden is one). On success `step` holds the ray, its first hit,
  // that hit's targetAt and f / pdf with the exact mixture pdf.
  struct GatherStep {
    Ray next;
    std::optional<Hit> hit;  // none only where media may still scatter light into the ray
    SurfacePoint point;
    ElementId target;
    Vec2 targetSt;  // the hit's local coordinates in target (a diffuse leaf)
    Rgb weight{0.0f};
    float pdf = 0;
  };
  // Next-event estimation through glass (glass_light.h) for a light sample whose shadow ray
  // from `origin` first hits glass at `glassHit` (t along the unit light direction):
  // f x transmitted L x weight / p_L, to be multiplied by the throughput; black unless an
  // emitter lies beyond the glass; at most `maxInterfaces` refractions (GlassLight::follow).
  // Black also for a bent chain when `bentStandsIn` (final's caustic stand-in holds that light).
  Rgb lightThroughGlass(const Bsdf& bsdf, Vec3 wo, Vec3 origin, const GatherSources& sources,
                        const DirectLightSample& light, const Hit& glassHit, int maxInterfaces, bool bentStandsIn,
                        uint32_t* rays) const;
  bool sampleGather(const SurfacePoint& point, const Bsdf& bsdf, Vec3 wo, const GatherSources& sources,
                    float uTechnique, float uSourceChoice, Vec2 uDirection, GatherStep* step, uint32_t* rays) const;

  const RenderScene& scene_;
  const LightSampler& lights_;
  const GatherMixture& mixture_;
  const Pass1Solution& solution_;
  const PinholeCamera& camera_;
  Pass2Settings settings_;
  MirrorLight mirrorLight_;
  GlassLight glassLight_;
  SceneMedia media_;
  MediumStack cameraMedia_;  // the media the camera is in
  bool glassLightOn_;  // the option, and the scene has what the technique needs (and no media)
  bool mirrorLightOn_;  // the option, and no media
  // Final mode: the probability with which a read of pass 1 adds its unshotLight (weighted by
  // its inverse): kUnshotGain times the share of light pass 1 still misses, at most 1; 0 for
  // a finished pass 1, whose images do not change.
  float unshotContinuation_ = 0;
};

}  // namespace twopass
