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
  // Share of BSDF (cosine) sampling in the gather mixture; the rest follows the links.
  // Measured on the Cornell box with blocks (1M-particle pass 1, 48 x 48, 32 spp, mean of
  // two seeds, relative MSE against a 4096-spp path-traced reference), guided / final:
  //   alpha 0.1: 0.0097 / 0.0028   0.2: 0.0058 / 0.0023   0.3: 0.0054 / 0.0021
  //   alpha 0.4: 0.0045 / 0.0018   0.5: 0.0044 / 0.0018   0.7: 0.0045 / 0.0017
  //   alpha 1.0: 0.0054 / 0.0023
  // Flat between 0.4 and 0.7, rising steeply below 0.3 where the directions the links
  // under-sample (light pass 1 attributed to coarse or missing sources) get large weights.
  // 0.5 sits in the middle of the flat part. (Those numbers are of the first mixture, with
  // uniform points on sources.) With points drawn by reflected power and specular links,
  // on the kitchen (1M-particle pass 1, 160 x 90, 64 spp, relative MSE against the 4096-spp
  // path-traced reference, one thread, about the same time per sample for every alpha),
  // guided / final: alpha 0.3: 0.096 / 0.0093, 0.5: 0.056 / 0.0072, 0.7: 0.052 / 0.0070,
  // 1.0 (BSDF only): guided = the path tracer's estimator / 0.0080. Still flat from 0.5
  // to 0.7 and steep below; 0.5 stayed.
  // Re-measured after the shadow-ray fix, the roulette's control variate and pass 1's
  // 0.1% incremental threshold (1M-particle pass 1, 160 x 90, 64 spp; the variance part of
  // relative MSE from two seeds, bench/variance_split.py; one thread, the time per sample
  // within 10% across alpha, a little lower at higher alpha):
  //                       alpha 0.5   0.7      0.8      1.0
  //   kitchen   guided    0.0319   0.0254   0.0248   0.0374  (seeds 3, 4: 0.0324, 0.0233, 0.0233)
  //   kitchen   final     0.00484  0.00450  0.00425  0.00563
  //   office    guided    0.0949   0.0807   0.0770   0.0721
  //   office    final     0.0352   0.0328   0.0330   0.0321
  //   Cornell   guided    0.00051  0.00048  0.00052  0.00086
  //   Cornell   final     0.00024  0.00022  0.00022  0.00031
  //   mirror room guided  0.0730   0.0707   0.0891
  //   mirror room final   0.00655  0.00753  0.00875
  // 0.7 is within a few per cent of the best everywhere but the office's guided (links
  // mislead there: a fifth of its link samples aim at points hidden or behind the surface)
  // and the mirror room's final (+15%, all its light comes by links); on the kitchen it
  // takes guided's variance down by a quarter against 0.5.
  float alpha = 0.7f;
  // A gather ray shorter than this many element sizes (sqrt of the hit leaf's area)
  // continues the path instead of reading the element average (final mode only): near
  // contacts and in corners the element average is furthest from the value where the ray
  // lands. First measured on the Cornell box at 128 spp, where factors 0 to 4 were within
  // the noise (relative MSE 0.00033-0.00036) and 1 was chosen. Re-measured (22 Dec) where it
  // matters, in long renders, whose error is mostly final's bias; relative MSE against the
  // references, which hold noise of their own (R, bench/SPEED_ACCURACY.md), factor 1 / 2 / 4:
  //   8M-particle pass 1, kitchen 4096 spp   0.000583 / 0.000459 / 0.000379  (R 0.00023)
  //                       Cornell box 2048   2.73e-5 / 2.47e-5 / 2.42e-5     (R 1.7e-5)
  //                       office 2048        0.00140 / 0.00134 / 0.00130     (R 0.0011)
  //                       country kitchen 1024 (factors 1 / 2): 0.00146 / 0.00144
  //   variance at 64 spp (1M particles) +3-6% at 2, +11-18% at 4; time +2-6% / +6-10%;
  //   kitchen `--time 1 / 4 / 16`, mean of three seeds: 1: 0.00460 / 0.00112 / 0.000623,
  //   2: 0.00502 / 0.00108 / 0.000546, 4: 0.00622 / 0.00119 / 0.000526.
  // 2 is better from a few hundred samples per pixel on and loses only at the 1 s point,
  // whose pass 1 is coarse (0.5M particles: large elements, so long "short" rays). The mean
  // bias moves a little further below zero (kitchen -0.14% -> -0.20%): the element values
  // read in contact regions were a little bright, which hid part of the long reads' deficit
  // at element resolution (bench/SPEED_ACCURACY.md, "Where final's mean bias comes from").
  // Renders of thousands of samples per pixel gain more from 4. It costs the mirror-room stress
  // scene, lit through one mirror only: variance at 64 spp 0.0076 (1) against 0.0125 (2).
  float shortRayFactor = 2.0f;
  // Final mode: at the first gathering point, link sources that look smaller than this
  // solid angle (sr) stand in for their light with pass 1's link irradiance, and gather rays
  // that hit them get zero weight (0 = off). See gather_mixture.h for which sources qualify.
  // Measured on the kitchen (160 x 90, 64 spp, relative MSE / mean bias against the 4096-spp
  // path-traced reference, one thread): off 0.00707 / +0.66%, 0.01 sr 0.00711 / +0.69%,
  // 0.05 sr 0.00730 / +0.75%, 0.1 sr 0.00947 / +1.36%, at the same time per sample: the
  // rays it saves are few and the coarse links' light it spreads adds bias. It does not pay,
  // so it is off; the option stays so the measurement can be repeated on other scenes.
  float linkStandInSolidAngle = 0.0f;
  // Final mode: a long gather ray reads the smooth (corner-interpolated, as the first-pass
  // image's --shading smooth) reflected radiosity instead of the flat element value. The
  // corner table is built with the gather tables (0.1 s on the repository kitchen, ~2 s on
  // the 1M-triangle one). Kitchen, 160 x 90, relative MSE / mean bias against the reference:
  // 1M-particle pass 1, 256 spp: flat 0.00322 / +0.75%, smooth 0.00305 / +0.59%; 60k
  // particles (a short --time), 128 spp: flat 0.00675 / +0.86%, smooth 0.00536 / +0.26%.
  // Office, 1M, 128 spp: 0.01897 both. It helps most where pass 1 is coarse.
  // Those runs were too bright (the shadow-ray bug, the old albedos); after the fixes the
  // interpolation read darker than the flat values: kitchen, 1M, 256 spp: flat 0.00155 /
  // -0.07%, smooth 0.00157 / -0.23%; 60k, 128 spp: flat 0.00432 / -0.03%, smooth 0.00365 /
  // -0.67%. So smooth reads are scaled per patch side to keep its energy
  // (GatherMixture::buildCornerValues): 1M 0.00156 / -0.09%, 60k 0.00356 / -0.16%; Cornell box
  // bias -0.12% -> -0.06%, office -0.39% -> -0.22%, relative MSE unchanged. Keeping each
  // leaf's own energy instead (an offset per leaf) was as noisy as flat: 60k 0.00436 / +0.03%.
  bool smoothGather = true;
  // Next-event estimation through the planar mirrors named by a gathering point's specular
  // links, MIS-weighted against the gather (mirror_light.h). Variance part of relative MSE at
  // 64 spp (bench/variance_split.py, two seeds), off -> on: scenes/stress/mirror-room (all
  // light through one mirror, 160 x 107) final 3.77 -> 0.097, guided 2285 -> 0.21; the
  // kitchen (160 x 90, 1M-particle pass 1) final 0.00535 -> 0.00512, guided 0.0431 -> 0.0344, and
  // the white speckles around the steel hood in final's 640-wide image are gone; cost there
  // final +7-15%, guided +21% (one thread, fastest of four or five runs).
  bool mirrorLight = true;
  // Next-event estimation through glass: a light sample whose shadow ray is blocked by glass
  // follows the ray through it, refracting, MIS-weighted against the gather (glass_light.h).
  // Variance part of relative MSE at 64 spp (bench/variance_split.py, seeds 1 and 2, 160 x 90),
  // off -> on, and the cost of a sample (one thread, 32 spp, old and new binaries at the same
  // time on the two cores, four rounds):
  //   office (glass partition), 1M-particle pass 1:  guided 0.0708 -> 0.0248, +2.5%
  //                                                  final  0.0318 -> 0.0082, within noise
  //   kitchen (glasses, a glass cabinet door), 1M:   guided 0.0211 -> 0.0189, +2.4%
  //                                                  final  0.00428 -> 0.00373, +5.8%
  //   country kitchen, 2M:                           guided 0.0582 -> 0.0414, +15%
  //                                                  final  0.0197 -> 0.0160, +5.6%
  //   scenes/stress/caustic (a glass sphere):        no change (its light does not pass flat glass)
  // Scenes without glass render bit-identically either way.
  bool glassLight = true;
  // ... always at gathering points where mirror links hold at least this share of the link
  // probability, below it with probability share / this (mirror_light.h). Two rays are not
  // worth it every time where little light comes through mirrors. Kitchen, final, one thread,
  // 32 spp, fastest of five, when it was a hard threshold (none below it): off 0.93 s; 0 (always)
  // 1.15 s, 0.05 1.01 s, 0.2 0.95 s, same variance and no speckles from 0.02 to 0.2 at 640 wide.
  // The hard threshold left the mirror room's rare gather hits of its 20000 W/(m^2 sr) emitter
  // with weight 1 where the floor's links dominate: one firefly made guided's 2 s point +13%.
  float mirrorLightFullShare = 0.1f;
  // Pass 1 as the control variate of the pass-1 roulette (gather_tracer.h): a path that
  // roulette ends adds pass 1's reflected radiance B_r / pi at the point it reached (times the
  // throughput), and a survivor adds the difference to it divided by the survival, so
  // roulette no longer zeroes the light it ends. Kitchen, guided, 160 x 90, 64 spp,
  // variance part of relative MSE (bench/variance_split.py, seeds 1 and 2), off -> on:
  // 0.0344 -> 0.0322; time +1.4% (one thread, 32 spp, fastest of five). Same measure on the
  // Cornell box: 0.000848 -> 0.000515 (the path tracer 0.00129); the office 0.0974 -> 0.0952. Smooth instead of
  // flat radiosity as C: 0.0321, no better, so C is the
  // flat element value in both modes. It does not let roulette end paths sooner:
  // window 3 / 10 gave 0.0386 / 0.0465 at 0.86 / 0.83 of the time, and without the throughput
  // floor 0.0437 (window 1) and 0.0805 (window 3): a path's own light from there on varies
  // far more than pass 1's error, and C takes away only the latter. `final` (roulette only
  // after short gather rays): 0.005117 -> 0.005113, no change.
  bool rouletteControlVariate = true;
  // Final mode: at the first gathering point, emitted light along mirror and glass chains
  // that next-event estimation cannot sample well (pass1_hmcr/specular_chain.h: reflections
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
  // it. A per-point choice, so the light is still counted once. Measured on
  // scenes/stress/caustic (a glass ball under a small lamp: 160 x 107, 1M-particle pass 1,
  // relative MSE against a 2048-spp path-traced image, seeds 1 and 2 at 64 spp / seed 3 at 512):
  //   share 0.1: 0.0050, 0.0055 / 0.0165    0.25: 0.0050, 0.0056 / 0.0162
  //   share 0.5: 0.0057, 0.0064 / 0.0170    every point: 0.066, 0.071 / 0.068 (the spot blurred)
  //   reflections only, at every point (09b1c63): 0.0049, 0.111 / 0.018 (its sparkles)
  // (The reference has sparkles of its own: the ranking, not the values, is the result.)
  // On the kitchen no point's share exceeds 0.25: its images are the same for 0.25 to 1000.
  float causticStandInMaxShare = 0.25f;
  GatherMode mode = GatherMode::Final;
};

}  // namespace twopass
