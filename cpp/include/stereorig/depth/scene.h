#pragma once
// A scene of planes and boxes with a ray caster: ground truth for the structured-light simulator and tests.
// Units are metres. Primitives live in the world frame; cameras are placed by `cam_from_world` poses.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

// The infinite plane {X : normal . X = offset} (normal need not be unit length; it is normalized).
// Both sides are surfaces.
struct ScenePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 1.0;
  double albedo = 1.0;  // reflectance in [0, 1] for the projected pattern and the ambient light
};

// A solid box: centre at the origin of its own frame, faces perpendicular to that frame's axes, `size` the
// full edge lengths. world_from_box = identity (plus a translation) gives an axis-aligned box.
struct SceneBox {
  Rigid3d world_from_box;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.2);
  double albedo = 1.0;
};

// What a ray hits first.
struct SceneHit {
  double t = 0.0;          // ray parameter: point = origin + t * direction
  Eigen::Vector3d normal;  // unit surface normal in the world frame, facing the ray's origin
  double albedo = 1.0;
};

class Scene {
 public:
  // Both check their argument (non-zero normal, finite offset, positive size, albedo in [0, 1]).
  Scene& AddPlane(const ScenePlane& plane);
  Scene& AddBox(const SceneBox& box);
  const std::vector<ScenePlane>& planes() const { return planes_; }
  const std::vector<SceneBox>& boxes() const { return boxes_; }
  bool empty() const { return planes_.empty() && boxes_.empty(); }

  // First hit with t in (t_min, t_max) along origin + t * direction (direction need not be unit).
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min, double t_max,
                 SceneHit* hit) const;
  // True when anything lies on the segment origin + t * direction, t in (t_min, t_max) (shadow rays).
  bool Occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min, double t_max) const;

 private:
  std::vector<ScenePlane> planes_;  // normals normalized on insertion
  std::vector<SceneBox> boxes_;
};

// Depth along the camera's optical axis (camera-frame Z, metres) of the first surface seen through each
// pixel centre: CV_32FC1 of the camera's size, NaN where the ray hits nothing or the pixel has no ray
// (non-invertible distortion). Any CameraModel; cam_from_world places the camera.
cv::Mat RenderDepth(const Scene& scene, const CameraModel& camera, const Rigid3d& cam_from_world);

}  // namespace stereorig
