#pragma once
// A rigid transform named by the frames it connects: `b_from_a` maps points in frame a to frame b,
// p_b = R p_a + t. Compose left to right as the names read: c_from_a = c_from_b * b_from_a.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stereorig {

struct Rigid3d {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) : R(rotation), t(translation) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R * p + t; }
  Rigid3d operator*(const Rigid3d& other) const { return {R * other.R, R * other.t + t}; }
  Rigid3d Inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  // 4x4 homogeneous matrix [R t; 0 0 0 1].
  Eigen::Matrix4d Matrix() const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = t;
    return T;
  }
  // Origin of frame b expressed in frame a (for cam_from_world: the camera centre in the world frame).
  Eigen::Vector3d InverseOrigin() const { return -(R.transpose() * t); }
};

}  // namespace stereorig
