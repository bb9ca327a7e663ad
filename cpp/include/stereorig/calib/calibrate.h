#pragma once
// Single-camera calibration from planar targets: Zhang's closed-form start (zhang.h), then Levenberg-Marquardt
// on the reprojection error of every corner over all intrinsics, distortion and per-view board poses
// (angle-axis + t), with a Schur-complement solver, optional robust loss and iterative outlier rejection.
// The covariance of the camera parameters comes from the Gauss-Newton normal equations at the optimum
// (the pose blocks eliminated by their Schur complement), scaled by the residual variance, as
// cv::calibrateCameraExtended does. Ceres stays inside the library (no Ceres type in this header).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

enum class RobustLoss { kNone, kHuber, kCauchy };

struct CalibrateOptions {
  ModelId model = ModelId::kPlumbBob;
  bool fix_principal_point = false;  // cx, cy held at the image centre (or at `initial`'s)
  bool fix_aspect_ratio = false;     // fx / fy held at 1 (or at `initial`'s ratio); fy is estimated
  bool zero_tangent_dist = false;    // p1 = p2 = 0 (Brown-Conrady models)
  // Radial coefficients estimated, ROS's -k: -1 = all of the model's (plumb_bob 3, rational_polynomial 6,
  // equidistant 4); fewer hold the higher ones at zero (k1, k2, k3, k4, k5, k6 in that order).
  int num_radial = -1;
  std::vector<std::string> fixed;      // parameter names ("fx", "k3", ...) held at their initial value
  std::optional<CameraModel> initial;  // initial guess (like CALIB_USE_INTRINSIC_GUESS); model must match
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;     // pixels: residual norm where the robust loss starts to down-weight
  double reject_outliers = 0;  // > 0: drop corners whose residual norm exceeds this many sigma, re-solve
  int max_iterations = 200;
  int threads = 0;  // Ceres threads; 0 = chosen from the problem size
};

struct RejectedCorner {
  int view = 0;
  int index = 0;        // index into that view's points
  double residual = 0;  // norm of the residual when it was rejected, pixels
};

struct CameraCalibrationResult {
  CameraModel camera;
  double rms = 0;                    // sqrt(mean squared residual norm) over kept corners, pixels
  std::vector<double> per_view_rms;  // over each view's kept corners
  std::vector<Rigid3d> cam_from_board;
  std::vector<std::vector<Eigen::Vector2d>> residuals;  // projected - observed, every corner
  std::vector<std::vector<bool>> inliers;               // false: rejected
  std::vector<RejectedCorner> rejected;
  std::vector<std::string> param_names;  // fx fy cx cy, then the model's coefficients
  Eigen::MatrixXd covariance;            // of params, in param_names order; zero rows for fixed ones
  Eigen::VectorXd std;                   // sqrt of covariance's diagonal
  Eigen::MatrixXd pose_std;              // V x 6: rx ry rz (rad) tx ty tz (object-point units)
  std::vector<bool> free;                // which params were estimated
  double sigma = 0;                      // residual standard deviation per coordinate used for covariance
  int iterations = 0;
  bool principal_point_assumed = false;  // Zhang's start needed the centre fallback
};

// object_points[v]: board points (planar, z = 0) seen in view v; image_points[v]: their pixels.
// Throws CalibrationError for too few views or points, non-planar targets and unobservable focal length,
// InvalidArgument for inconsistent inputs.
CameraCalibrationResult CalibrateCamera(const std::vector<std::vector<Eigen::Vector3d>>& object_points,
                                        const std::vector<std::vector<Eigen::Vector2d>>& image_points, int width,
                                        int height, const CalibrateOptions& options = {});

// Parameter names of a model in the order of CameraModel::params().
std::vector<std::string> ParameterNames(ModelId model);

// Throws InvalidArgument for options CalibrateCamera would refuse (num_radial out of range, unknown `fixed` names,
// tangential terms the model lacks, fy held with fix_aspect_ratio), before any image is read: a caller that
// detects boards first fails at once instead of after the detection.
void CheckCalibrateOptions(const CalibrateOptions& options);

// One-sigma projection uncertainty (pixels, the larger axis of the 2x2 covariance) of each pixel's ray,
// propagating the camera-parameter covariance through the projection with the ray held fixed in the
// camera frame. NaN where the pixel cannot be unprojected.
std::vector<double> ProjectionUncertainty(const CameraCalibrationResult& result, const double* pixels, std::size_t n);

}  // namespace stereorig
