// The pinhole camera: field of view, orientation, aspect ratio, projection.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "scene/camera_rays.h"

namespace twopass {
namespace {

Camera testCamera() {
  Camera c;
  c.position = {1, 2, 3};
  c.forward = {0, 0, -1};
  c.up = {0, 1, 0};
  c.yfov = 0.8f;
  return c;
}

float angleBetween(Vec3 a, Vec3 b) { return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.0f, 1.0f)); }

TEST(PinholeCamera, CentreRayIsTheViewingDirection) {
  const PinholeCamera camera(testCamera(), 200, 100);
  const Ray r = camera.generateRay(100, 50);
  EXPECT_EQ(r.origin, Vec3(1, 2, 3));
  EXPECT_NEAR(r.direction.z, -1.0f, 1e-6f);
  EXPECT_NEAR(length(r.direction), 1.0f, 1e-6f);
}

TEST(PinholeCamera, VerticalFovAndHorizontalFromAspectRatio) {
  const PinholeCamera camera(testCamera(), 200, 100);
  // Top edge centre: yfov / 2 above the axis, towards +y (row 0 is the top).
  const Ray top = camera.generateRay(100, 0);
  EXPECT_NEAR(angleBetween(top.direction, {0, 0, -1}), 0.4f, 1e-5f);
  EXPECT_GT(top.direction.y, 0.0f);
  // Right edge centre: atan(tan(yfov / 2) * W / H), towards +x = cross(forward, up).
  const Ray right = camera.generateRay(200, 50);
  EXPECT_NEAR(angleBetween(right.direction, {0, 0, -1}), std::atan(std::tan(0.4f) * 2.0f), 1e-5f);
  EXPECT_GT(right.direction.x, 0.0f);
}

TEST(PinholeCamera, OrientationFollowsForwardAndUp) {
  Camera c = testCamera();
  c.forward = {1, 0, 0};
  c.up = {0, 0, 1};
  const PinholeCamera camera(c, 64, 64);
  EXPECT_NEAR(camera.right().y, -1.0f, 1e-6f);  // cross((1,0,0), (0,0,1)) = (0,-1,0)
  const Ray topLeft = camera.generateRay(0, 0);
  EXPECT_GT(topLeft.direction.z, 0.0f);  // up
  EXPECT_GT(topLeft.direction.y, 0.0f);  // left = -right = +y
}

TEST(PinholeCamera, ProjectInvertsGenerateRay) {
  Camera c = testCamera();
  c.forward = normalize(Vec3(0.3f, -0.2f, -1));
  c.up = normalize(cross(cross(c.forward, Vec3(0, 1, 0)), c.forward));
  const PinholeCamera camera(c, 320, 240);
  for (float fx : {0.5f, 10.25f, 160.0f, 319.5f})
    for (float fy : {0.5f, 100.75f, 239.5f}) {
      const Ray r = camera.generateRay(fx, fy);
      float px = -1, py = -1;
      ASSERT_TRUE(camera.project(r.origin + r.direction * 7.0f, &px, &py));
      EXPECT_NEAR(px, fx, 2e-3f);
      EXPECT_NEAR(py, fy, 2e-3f);
    }
  EXPECT_FALSE(camera.project(c.position - c.forward, nullptr, nullptr));  // behind
}

TEST(PinholeCamera, RejectsBadCameras) {
  Camera c = testCamera();
  EXPECT_THROW(PinholeCamera(c, 0, 10), InputError);
  c.yfov = 3.2f;
  EXPECT_THROW(PinholeCamera(c, 10, 10), InputError);
  c = testCamera();
  c.up = c.forward;
  EXPECT_THROW(PinholeCamera(c, 10, 10), InputError);
}

}  // namespace
}  // namespace twopass
