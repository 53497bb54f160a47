// A pinhole camera over twopass::Camera: film position (x + u, y + v) in pixels, row 0 at
// the top, to a world-space ray. Shared by the path tracer, pass 1's preview and pass 2.
#pragma once

#include "core/math.h"
#include "scene/render_scene.h"
#include "scene/scene_description.h"

namespace twopass {

class PinholeCamera {
 public:
  // Throws InputError for a non-positive resolution, a field of view outside (0, pi), or
  // forward/up vectors that are zero or parallel. The horizontal extent follows
  // width / height (Camera::aspectRatio is the file's hint, not used here).
  PinholeCamera(const Camera& camera, int width, int height);

  // filmX in [0, width), filmY in [0, height): a pixel (x, y) covers [x, x+1) x [y, y+1).
  // The direction is unit length.
  Ray generateRay(float filmX, float filmY) const;

  // Film position of a world point in front of the camera; false when it is behind the
  // camera plane or outside the film.
  bool project(Vec3 worldPoint, float* filmX, float* filmY) const;

  Vec3 position() const { return position_; }
  Vec3 forward() const { return forward_; }
  Vec3 right() const { return right_; }  // +x of the image
  Vec3 up() const { return up_; }        // -y of the image (row 0 is the top)
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  Vec3 position_, forward_, right_, up_;
  float tanHalfWidth_ = 0, tanHalfHeight_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace twopass
