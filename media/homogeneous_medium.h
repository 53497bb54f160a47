// The Medium of a homogeneous HomogeneousMedium (media/medium.h): Beer-Lambert
// transmittance, free flights sampled with one-sample MIS over the RGB channels (a channel
// chosen uniformly, the density the mean of the three: unbiased in every channel of a
// coloured medium, REFERENCES.md media section), and the Henyey-Greenstein phase function.
#pragma once

#include "media/medium.h"

namespace twopass {

// Henyey-Greenstein for unit directions wo and wi pointing away from the scattering point:
// forward scattering (g > 0) favours wi = -wo. Normalized over the sphere of wi.
float henyeyGreenstein(Vec3 wo, Vec3 wi, float g);
// wi with density henyeyGreenstein(wo, wi, g) (returned in *pdf), from two uniform numbers.
Vec3 sampleHenyeyGreenstein(Vec3 wo, float g, Vec2 u, float* pdf);

class HomogeneousMediumModel final : public Medium {
 public:
  explicit HomogeneousMediumModel(const HomogeneousMedium& medium) : medium_(medium) {}

  // A channel k chosen by uChannel, t = -ln(1 - uDistance) / sigma_t[k]. A scattering event
  // before tMax has weight T(t) sigma_s / p(t), p(t) the mean over channels of
  // sigma_t[c] T_c(t); none has weight T(tMax) / P, P the mean of T_c(tMax).
  FreeFlight sampleFreeFlight(float tMax, float uDistance, float uChannel) const override;
  Rgb transmittance(float distance) const override;
  float phase(Vec3 wo, Vec3 wi) const override { return henyeyGreenstein(wo, wi, medium_.g); }
  Vec3 samplePhase(Vec3 wo, Vec2 u, float* pdf) const override {
    return sampleHenyeyGreenstein(wo, medium_.g, u, pdf);
  }

 private:
  HomogeneousMedium medium_;
};

}  // namespace twopass
