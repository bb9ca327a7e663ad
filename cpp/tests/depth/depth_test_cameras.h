#pragma once
// Cameras and an OpenCV-based ray helper shared by the depth-processing tests (H-depth's tests).
#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "stereorig/camera/camera_model.h"

namespace depth_test {

// A Kinect-like IR camera with mild plumb_bob distortion, and a colour camera with different intrinsics.
inline stereorig::CameraModel DepthCamera() {
  Eigen::Matrix3d K;
  K << 580.0, 0, 319.2, 0, 581.0, 241.3, 0, 0, 1;
  return stereorig::CameraModel::FromK(stereorig::ModelId::kPlumbBob, K, {-0.12, 0.21, 0.0011, -0.0007, -0.08}, 640,
                                       480);
}
inline stereorig::CameraModel ColorCamera() {
  Eigen::Matrix3d K;
  K << 525.0, 0, 322.6, 0, 524.0, 236.8, 0, 0, 1;
  return stereorig::CameraModel::FromK(stereorig::ModelId::kPlumbBob, K, {0.18, -0.33, -0.0009, 0.0012, 0.12}, 640,
                                       480);
}

inline cv::Mat Kmat(const stereorig::CameraModel& c) {
  return (cv::Mat_<double>(3, 3) << c.fx(), 0, c.cx(), 0, c.fy(), c.cy(), 0, 0, 1);
}
inline cv::Mat Dmat(const stereorig::CameraModel& c) { return cv::Mat(c.dist(), true).reshape(1, 1); }

// Normalized rays (x, y) of pixels by cv::undistortPoints, iterated to convergence (the independent inverse).
inline std::vector<cv::Point2d> CvRays(const stereorig::CameraModel& c, const std::vector<cv::Point2d>& px) {
  std::vector<cv::Point2d> out;
  cv::undistortPoints(px, out, Kmat(c), Dmat(c), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  return out;
}

}  // namespace depth_test
