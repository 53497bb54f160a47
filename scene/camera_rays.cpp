#include "scene/camera_rays.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace twopass {

PinholeCamera::PinholeCamera(const Camera& camera, int width, int height) : width_(width), height_(height) {
  const std::string where = "camera '" + camera.name + "': ";
  if (width <= 0 || height <= 0)
    throw InputError(where + "resolution " + std::to_string(width) + " x " + std::to_string(height) + " is not positive");
  if (!(camera.yfov > 0.0f && camera.yfov < kPi))
    throw InputError(where + "vertical field of view " + std::to_string(camera.yfov) + " rad is not in (0, pi)");
  if (!isFinite(camera.position)) throw InputError(where + "position is not finite");
  const float forwardLength = length(camera.forward);
  if (!(forwardLength > 0.0f) || !std::isfinite(forwardLength)) throw InputError(where + "forward vector is zero");
  forward_ = camera.forward / forwardLength;
  // Re-orthogonalize: a slightly skewed up vector from a file must not shear the image.
  const Vec3 side = cross(forward_, camera.up);
  const float sideLength = length(side);
  if (!(sideLength > 1e-6f)) throw InputError(where + "up vector is zero or parallel to the viewing direction");
  right_ = side / sideLength;
  up_ = cross(right_, forward_);
  position_ = camera.position;
  tanHalfHeight_ = std::tan(0.5f * camera.yfov);
  tanHalfWidth_ = tanHalfHeight_ * float(width) / float(height);
}

Ray PinholeCamera::generateRay(float filmX, float filmY) const {
  const float sx = (2.0f * filmX / float(width_) - 1.0f) * tanHalfWidth_;
  const float sy = (1.0f - 2.0f * filmY / float(height_)) * tanHalfHeight_;
  return Ray{position_, normalize(forward_ + right_ * sx + up_ * sy)};
}

bool PinholeCamera::project(Vec3 worldPoint, float* filmX, float* filmY) const {
  const Vec3 d = worldPoint - position_;
  const float z = dot(d, forward_);
  if (!(z > 0.0f)) return false;
  const float sx = dot(d, right_) / (z * tanHalfWidth_);
  const float sy = dot(d, up_) / (z * tanHalfHeight_);
  const float x = 0.5f * (sx + 1.0f) * float(width_);
  const float y = 0.5f * (1.0f - sy) * float(height_);
  if (!(x >= 0.0f && x < float(width_) && y >= 0.0f && y < float(height_))) return false;
  if (filmX) *filmX = x;
  if (filmY) *filmY = y;
  return true;
}

}  // namespace twopass
