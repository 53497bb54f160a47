// Solid angle of a triangle and Arvo's uniform sampling of it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "scene/render_scene.h"
#include "scene/scene_builder.h"
#include "scene/spherical_triangle.h"

namespace twopass {
namespace {

TEST(SphericalTriangle, SolidAngleOfKnownTriangles) {
  const double kPiD = 3.14159265358979323846;
  // One octant of the sphere: pi / 2.
  EXPECT_NEAR(sphericalTriangleSolidAngle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), kPiD / 2, 1e-9);
  EXPECT_NEAR(sphericalTriangleSolidAngle({1, 1, 1}, {3, 1, 1}, {1, 1.5f, 1}, {1, 1, 1.25f}), kPiD / 2, 1e-6);
  // A unit square at distance 1 over its corner (two triangles): a rectangle a x b at
  // distance d over a corner subtends atan(ab / (d sqrt(a^2 + b^2 + d^2))) = pi / 6 here.
  const double square = sphericalTriangleSolidAngle({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}) +
                         sphericalTriangleSolidAngle({0, 0, 0}, {0, 0, 1}, {1, 1, 1}, {0, 1, 1});
  EXPECT_NEAR(square, std::atan(1.0 / std::sqrt(3.0)), 1e-6);
  EXPECT_EQ(sphericalTriangleSolidAngle({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 1}), 0.0);  // seen edge-on
}

// Three triangles: a general one (0.97 sr), a small far one (3.6e-4 sr, below the light
// sampler's 1e-3 sr threshold for this sampling), and a large close one (5.2 sr).
TEST(SphericalTriangle, SamplesAreUniformOverTheSubtendedSolidAngle) {
  struct Case {
    Vec3 p0, p1, p2, reference;
  };
  const Case cases[] = {
      {{-0.3f, 0.2f, 1.0f}, {1.5f, -0.4f, 0.6f}, {0.2f, 1.1f, 0.3f}, {0.1f, 0.1f, -0.2f}},
      {{-0.03f, 0.02f, 2.0f}, {0.05f, -0.01f, 2.1f}, {0.01f, 0.04f, 1.9f}, {0.0f, 0.0f, 0.0f}},
      {{-3.0f, -2.0f, 0.5f}, {4.0f, -1.0f, 0.4f}, {0.0f, 5.0f, 0.3f}, {0.2f, 0.1f, 0.0f}},
  };
  for (const Case& c : cases) {
    SceneDescription d;
    addTriangle(d, c.p0, c.p1, c.p2, addMaterial(d, Material{}));
    const RenderScene scene(std::move(d));
    // Four sub-triangles by the edge midpoints: their share of samples = share of solid angle.
    const Vec3 m01 = (c.p0 + c.p1) * 0.5f, m12 = (c.p1 + c.p2) * 0.5f, m20 = (c.p2 + c.p0) * 0.5f;
    const Vec3 parts[4][3] = {{c.p0, m01, m20}, {m01, c.p1, m12}, {m20, m12, c.p2}, {m01, m12, m20}};
    const double total = sphericalTriangleSolidAngle(c.reference, c.p0, c.p1, c.p2);
    double counts[4] = {0, 0, 0, 0};
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
      RandomStream rng(9, uint64_t(i), 0);
      const Vec3 dir = sampleSphericalTriangle(c.reference, c.p0, c.p1, c.p2, total, rng.next2D());
      ASSERT_NEAR(length(dir), 1.0f, 1e-5f);
      const auto hit = scene.intersect({c.reference, dir});
      ASSERT_TRUE(hit.has_value()) << "solid angle " << total << ": sample " << i << " misses the triangle";
      // Which part: barycentric coordinates relative to the big triangle.
      const float b1 = hit->b1, b2 = hit->b2, b0 = 1 - b1 - b2;
      const int part = b0 > 0.5f ? 0 : (b1 > 0.5f ? 1 : (b2 > 0.5f ? 2 : 3));
      counts[part] += 1;
    }
    for (int k = 0; k < 4; ++k) {
      const double expected =
          sphericalTriangleSolidAngle(c.reference, parts[k][0], parts[k][1], parts[k][2]) / total;
      EXPECT_NEAR(counts[k] / n, expected, 4 * std::sqrt(expected * (1 - expected) / n) + 1e-4)
          << "solid angle " << total << ", part " << k;
    }
  }
}

}  // namespace
}  // namespace twopass
