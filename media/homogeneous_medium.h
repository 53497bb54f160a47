// The Medium of a homogeneous HomogeneousMedium (media/medium.h): Beer-Lambert
// transmittance, free flights drawn from one channel's density with the densities of all
// three reported for MIS over the channels (unbiased in every channel of a coloured medium,
// REFERENCES.md media section), and the Henyey-Greenstein phase function.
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

  // t = -ln(1 - uDistance) / sigma_t[hero]: an event before tMax has f = T(t) sigma_s and
  // p_c = sigma_t,c T_c(t); none has f = T(tMax) and p_c = T_c(tMax) (media/medium.h).
  FreeFlight sampleFreeFlight(float tMax, float uDistance, int heroChannel) const override;
  Rgb transmittance(float distance) const override;
  float phase(Vec3 wo, Vec3 wi) const override { return henyeyGreenstein(wo, wi, medium_.g); }
  Vec3 samplePhase(Vec3 wo, Vec2 u, float* pdf) const override {
    return sampleHenyeyGreenstein(wo, medium_.g, u, pdf);
  }

 private:
  HomogeneousMedium medium_;
};

}  // namespace twopass
