#pragma once
// The residual of one board corner: project(model, params, cam_from_board * X) - observed pixel, templated
// so that Ceres differentiates the very model code the library projects with (camera/models.h).
#include <ceres/rotation.h>

#include <Eigen/Core>

#include "stereorig/camera/models.h"

namespace stereorig::calib_internal {

// Pose block layout: angle-axis (3) then translation (3), cam_from_board.
constexpr int kPoseSize = 6;

template <typename Model>
struct CornerReprojection {
  static constexpr int kNumParams = 4 + Model::kNumDist;

  // aspect > 0 ties fx to aspect * fy (the fx entry of the parameter block is then ignored).
  CornerReprojection(const Eigen::Vector3d& board_point, const Eigen::Vector2d& observed, double aspect)
      : X(board_point), uv(observed), aspect_ratio(aspect) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* pose, T* residual) const {
    const T Xb[3] = {T(X.x()), T(X.y()), T(X.z())};
    T p[3];
    ceres::AngleAxisRotatePoint(pose, Xb, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    T params[kNumParams];
    for (int i = 0; i < kNumParams; ++i) params[i] = intrinsics[i];
    if (aspect_ratio > 0) params[0] = T(aspect_ratio) * intrinsics[1];
    T projected[2];
    if (!ImgFromCam<Model, T>(params, p, projected)) return false;  // behind the camera: step rejected
    residual[0] = projected[0] - T(uv.x());
    residual[1] = projected[1] - T(uv.y());
    return true;
  }

  Eigen::Vector3d X;
  Eigen::Vector2d uv;
  double aspect_ratio;
};

}  // namespace stereorig::calib_internal
