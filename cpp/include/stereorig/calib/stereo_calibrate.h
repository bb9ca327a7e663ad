#pragma once
// Joint stereo calibration: both cameras' intrinsics and distortion, the rig pose right_from_left (OpenCV's
// R, T) and one board pose per pair (left_from_board), optimized together by Levenberg-Marquardt on the
// reprojection error of every corner in both images; or, with fix_intrinsics, the rig and board poses only
// (cv::stereoCalibrate's default). Covariance as in calibrate.h, over the camera parameters and the rig pose.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "stereorig/calib/calibrate.h"
#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

struct StereoCalibrateOptions {
  bool fix_intrinsics = false;  // keep both cameras as given (cv::CALIB_FIX_INTRINSIC)
  // Per-camera parameter options (model is taken from the given cameras; `initial` is ignored: the given
  // cameras are the start). Only used when fix_intrinsics is false.
  CalibrateOptions left, right;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;
  int max_iterations = 200;
  // A pair whose own right_from_left differs from the median by more than this is dropped (a board numbered
  // from opposite ends in the two images, or a bad detection).
  double max_pair_rotation_deg = 5.0;
};

struct DroppedPair {
  int pair = 0;
  std::string reason;
};

struct StereoCalibrationResult {
  CameraModel left, right;
  Rigid3d right_from_left;                      // OpenCV's R, T
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();  // [T]x R
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();  // K2^-T E K1^-1, F(2,2) = 1 when possible
  double rms = 0;                               // over the corners of both images
  double rms_left = 0, rms_right = 0;
  std::vector<int> pairs;                     // indices (into the inputs) of the pairs used
  std::vector<double> per_pair_rms;           // per used pair, both images
  std::vector<double> per_pair_epipolar_rms;  // distance of right ideal points to their epipolar lines, px
  std::vector<Rigid3d> left_from_board;
  std::vector<DroppedPair> dropped;
  std::vector<std::string> param_names;  // left.fx ... right.fx ... rx ry rz tx ty tz
  Eigen::MatrixXd covariance;            // over param_names (held ones: zero rows)
  Eigen::VectorXd std;
  Eigen::Vector3d rotation_std = Eigen::Vector3d::Zero();     // angle-axis of R, rad
  Eigen::Vector3d translation_std = Eigen::Vector3d::Zero();  // of T, object-point units
  double baseline_std = 0;                                    // of |T|
  double sigma = 0;
  int iterations = 0;
};

// object_points[i], left_points[i], right_points[i]: the same board corners of pair i seen by both cameras.
StereoCalibrationResult StereoCalibrate(const std::vector<std::vector<Eigen::Vector3d>>& object_points,
                                        const std::vector<std::vector<Eigen::Vector2d>>& left_points,
                                        const std::vector<std::vector<Eigen::Vector2d>>& right_points,
                                        const CameraModel& left, const CameraModel& right,
                                        const StereoCalibrateOptions& options = {});

}  // namespace stereorig
