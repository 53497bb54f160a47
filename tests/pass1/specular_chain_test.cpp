#include "pass1_hmcr/specular_chain.h"

#include <gtest/gtest.h>

namespace twopass {
namespace {

SpecularChain chainOf(std::initializer_list<std::pair<bool, bool>> vertices) {
  SpecularChain chain;
  for (const auto& [refraction, planarMirror] : vertices) chain.add(refraction, planarMirror);
  return chain;
}

// The classes pass 2's light sampling covers: the glass light (refractions only, up to its
// reach) and the mirror light (one reflection in a planar mirror). Everything else with a
// specular vertex is the gather's alone.
TEST(SpecularChain, ClassifiesAsPass2sLightSamplingReachesPaths) {
  EXPECT_FALSE(SpecularChain{}.gatherOnly());  // no specular vertex: ordinary light
  EXPECT_FALSE(chainOf({{false, true}}).gatherOnly());             // one planar mirror
  EXPECT_TRUE(chainOf({{false, false}}).gatherOnly());             // curved mirror, or a reflection on glass
  EXPECT_TRUE(chainOf({{false, true}, {false, true}}).gatherOnly());  // two planar mirrors
  EXPECT_FALSE(chainOf({{true, false}, {true, false}}).gatherOnly());  // through a pane
  EXPECT_TRUE(chainOf({{true, false}, {false, false}, {true, false}}).gatherOnly());  // a reflection inside glass
  EXPECT_TRUE(chainOf({{true, false}, {false, true}}).gatherOnly());  // glass, then a planar mirror
  SpecularChain refractions;
  for (int k = 0; k < SpecularChain::kMaxRefractions; ++k) refractions.add(true, false);
  EXPECT_FALSE(refractions.gatherOnly());
  refractions.add(true, false);
  EXPECT_TRUE(refractions.gatherOnly());  // beyond the glass light's reach
}

}  // namespace
}  // namespace twopass
