// Options of pass 2, the per-pixel ray tracing with final gather (METHOD.md section 2).
#pragma once

#include <cstdint>

#include "image/camera_render.h"

namespace twopass {

// What a gather ray returns at the diffuse surface it hits.
enum class GatherMode : uint8_t {
  // The first-pass reflected radiosity of the hit leaf / pi (emission excluded: direct
  // light is next-event estimation's), except after short gather rays, which continue the
  // path. Fast, slightly biased by the element averages.
  Final,
  // Unbiased path tracing whose diffuse vertices all sample the link mixture.
  Guided,
};

// The shared camera-render settings (16 samples per pixel by default), then pass 2's own.
struct Pass2Settings : CameraRenderSettings {
  // Share of BSDF (cosine) sampling in the gather mixture without adaptiveShare; the rest
  // follows the links. 0.7 is within a few per cent of the best fixed share on every measured
  // scene but the office's guided and the mirror room's final.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::alpha".
  float alpha = 0.7f;
  // Each gathering point takes the BSDF share learned for its chain head from a few gather
  // samples before the render (pass2_gather/mixture_learning.h, --adaptive-mixture) instead of
  // alpha: low where links find light that cosine sampling rarely does (a sun patch), 1 where
  // they do not help (then no link pdf is evaluated either).
  // Measured: bench/SPEED_ACCURACY.md, "An adaptive gather mixture" and its second attempt.
  bool adaptiveShare = true;
  // Smallest alpha accepted (--alpha, pass 2): the BSDF share finds the light pass 1 missed.
  static constexpr float kMinAlpha = 1e-3f;
  // Guided mode at points in media: the share of phase-function sampling in the mixture with
  // the links of the point's volume element and its ancestors (volume_mixture.h,
  // GatherMixture::phaseShare); at least kMinAlpha, so light pass 1 missed is still found.
  // 1 (phase sampling alone, no link pdf evaluated): valued by pass 1's own radiance field,
  // every fixed share below it had more variance on average on the dusty kitchen, the thin
  // beam, the hazy office and the dense fog (0.9: 1.03x, 1.00x, 1.57x, 0.97x; 0.5: 1.8-7x);
  // the links at a volume leaf are few and miss the phase function.
  // Measured: bench/MEDIA.md, "The mixture at points in media".
  // (A share learned per chain head, pass2_gather/volume_learning.h, gained nothing on the
  // same field and is not an option: bench/MEDIA.md.)
  float mediumPhaseShare = 1.0f;
  // A gather ray shorter than this many element sizes (sqrt of the hit leaf's area)
  // continues the path instead of reading the element average (final mode only): near
  // contacts and in corners the element average is furthest from the value where the ray
  // lands. 2 is better from a few hundred samples per pixel on; 4 pays at thousands.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::shortRayFactor".
  float shortRayFactor = 2.0f;
  // Gathering points on each segment of a camera path in a scattering medium (before the first
  // diffuse hit), at stratified distances: each adds its single scattering by next-event
  // estimation and one gather ray. Measured: bench/MEDIA.md, "Gathering points in media".
  int mediumPoints = 1;
  static constexpr int kMaxMediumPoints = 16;
  // Final mode: at the first gathering point, link sources that look smaller than this
  // solid angle (sr) stand in for their light with pass 1's link irradiance, and gather rays
  // that hit them get zero weight (0 = off). See gather_mixture.h for which sources qualify.
  // Off: on the kitchen it saved few rays and added bias; kept to repeat on other scenes.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::linkStandInSolidAngle".
  float linkStandInSolidAngle = 0.0f;
  // Final mode: a long gather ray reads the smooth (corner-interpolated, as the first-pass
  // image's --shading smooth) reflected radiosity, scaled per patch side to keep its energy
  // (GatherMixture::buildCornerValues), instead of the flat element value: it helps most
  // where pass 1 is coarse. Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::smoothGather".
  bool smoothGather = true;
  // Next-event estimation through the planar mirrors named by a gathering point's specular
  // links, MIS-weighted against the gather (mirror_light.h): light samples then reach light that
  // comes only by a mirror (the mirror room), and the kitchen's steel hood loses its speckles.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::mirrorLight".
  bool mirrorLight = true;
  // Next-event estimation through glass: a light sample whose shadow ray is blocked by glass
  // follows the ray through it, refracting, MIS-weighted against the gather (glass_light.h):
  // less variance behind glass, most in the office; scenes without glass render bit-identically.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::glassLight".
  bool glassLight = true;
  // ... always at gathering points where mirror links hold at least this share of the link
  // probability, below it with probability share / this (mirror_light.h). Two rays are not
  // worth it every time where little light comes through mirrors; a hard cut-off made fireflies.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::mirrorLightFullShare".
  float mirrorLightFullShare = 0.1f;
  // Pass 1 as the control variate of the pass-1 roulette (gather_tracer.h): a path that
  // roulette ends adds pass 1's reflected radiance B_r / pi at the point it reached (times the
  // throughput), and a survivor adds the difference to it divided by the survival, so
  // roulette no longer zeroes the light it ends: less variance in guided for little time, no
  // change in final. The variate is the flat element value in both modes (smooth was no better).
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::rouletteControlVariate".
  bool rouletteControlVariate = true;
  // Final mode: at the first gathering point, emitted light along mirror and glass chains
  // that next-event estimation cannot sample well (pass1_solution/specular_chain.h: reflections
  // in curved glass and steel, several mirrors, refractions that curved glass bends, more
  // than SpecularChain::kMaxRefractions refractions) comes from pass 1's kLinkCaustic links,
  // and gather rays (and glass-light samples) that find it give it weight 0, so it is counted
  // once. Such light is what the rare gather rays that reach a lamp through a tumbler make
  // into sparkles; the links spread it over pass 1's elements.
  // Measured in bench/SPEED_ACCURACY.md ("Caustic stand-ins").
  bool causticStandIn = true;
  // ... but only at points where that light is at most this share of pass 1's irradiance
  // there: where it is much of the light (a focused caustic, the shadow of a glass) its shape
  // matters more than its noise, the gather finds it often, and element resolution would blur
  // it. A per-point choice, so the light is still counted once. 0.1 and 0.25 tied on the
  // caustic stress scene, larger shares blurred its spot.
  // Measured: bench/SPEED_ACCURACY.md, "Pass2Settings::causticStandInMaxShare".
  float causticStandInMaxShare = 0.25f;
  GatherMode mode = GatherMode::Final;
};

}  // namespace twopass
