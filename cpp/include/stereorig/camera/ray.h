#pragma once
// The set of world points that image to one pixel: origin + lambda * direction, lambda > 0.
#include <Eigen/Core>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

struct Ray {
  Eigen::Vector3d origin;     // camera centre, world frame
  Eigen::Vector3d direction;  // unit vector, world frame
  Eigen::Vector3d At(double lambda) const { return origin + lambda * direction; }
};

// Viewing ray of `pixel` for a camera at `cam_from_world`. Throws InvalidArgument if the pixel cannot
// be unprojected (the distortion does not invert there).
Ray PixelRay(const CameraModel& camera, const Rigid3d& cam_from_world, const Eigen::Vector2d& pixel);

}  // namespace stereorig
