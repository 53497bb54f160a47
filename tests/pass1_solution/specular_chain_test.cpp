#include "pass1_solution/specular_chain.h"

#include <gtest/gtest.h>

#include <cmath>

namespace twopass {
namespace {

constexpr Vec3 kDown{0.0f, 0.0f, -1.0f};

// Vertices as (refraction, on a planar mirror), all leaving in the direction they came in.
SpecularChain chainOf(std::initializer_list<std::pair<bool, bool>> vertices) {
  SpecularChain chain;
  for (const auto& [refraction, planarMirror] : vertices) chain.add(refraction, planarMirror, kDown, kDown);
  return chain;
}

// The classes pass 2's light sampling covers: the glass light (refractions only, up to its
// reach, leaving the glass parallel to where they entered it) and the mirror light (one
// reflection in a planar mirror). Everything else with a specular vertex is the gather's alone.
TEST(SpecularChain, ClassifiesAsPass2sLightSamplingReachesPaths) {
  EXPECT_FALSE(SpecularChain{}.gatherOnly());  // no specular vertex: ordinary light
  EXPECT_FALSE(chainOf({{false, true}}).gatherOnly());             // one planar mirror
  EXPECT_TRUE(chainOf({{false, false}}).gatherOnly());             // curved mirror, or a reflection on glass
  EXPECT_TRUE(chainOf({{false, true}, {false, true}}).gatherOnly());  // two planar mirrors
  EXPECT_FALSE(chainOf({{true, false}, {true, false}}).gatherOnly());  // through a pane
  EXPECT_TRUE(chainOf({{true, false}, {false, false}, {true, false}}).gatherOnly());  // a reflection inside glass
  EXPECT_TRUE(chainOf({{true, false}, {false, true}}).gatherOnly());  // glass, then a planar mirror
  SpecularChain refractions;
  for (int k = 0; k < SpecularChain::kMaxRefractions; ++k) refractions.add(true, false, kDown, kDown);
  EXPECT_FALSE(refractions.gatherOnly());
  refractions.add(true, false, kDown, kDown);
  EXPECT_TRUE(refractions.gatherOnly());  // beyond the glass light's reach
}

// Refractions that bend the light (curved glass: a tumbler, a wine glass, a lens) leave it
// where the glass light's ray does not land on the light it aimed at: the gather's alone.
// The class depends only on the directions into and out of the whole chain, so a light path
// and its reverse agree.
TEST(SpecularChain, RefractionsThatBendTheLightAreGatherOnly) {
  const Vec3 in = kDown;
  const Vec3 inside = normalize(Vec3{0.3f, 0.0f, -1.0f});
  auto deviatedBy = [&](float sine) {
    const Vec3 out{sine, 0.0f, -std::sqrt(1.0f - sine * sine)};
    SpecularChain forward, reverse;
    forward.add(true, false, in, inside);
    forward.add(true, false, inside, out);
    reverse.add(true, false, -out, -inside);
    reverse.add(true, false, -inside, -in);
    EXPECT_EQ(forward.gatherOnly(), reverse.gatherOnly()) << sine;
    return forward.gatherOnly();
  };
  EXPECT_FALSE(deviatedBy(0.0f));  // a pane: out of the glass as it went in
  EXPECT_FALSE(deviatedBy(0.5f * SpecularChain::kMaxDeviation));
  EXPECT_TRUE(deviatedBy(2.0f * SpecularChain::kMaxDeviation));
  EXPECT_TRUE(deviatedBy(0.3f));  // through a curved wall
  SpecularChain backwards;  // turned round inside the glass without a reflection: not a pane
  backwards.add(true, false, in, inside);
  backwards.add(true, false, inside, -in);
  EXPECT_TRUE(backwards.gatherOnly());
}

}  // namespace
}  // namespace twopass
