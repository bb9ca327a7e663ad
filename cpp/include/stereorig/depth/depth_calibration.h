#pragma once
// Depth-camera (Kinect v1 / PrimeSense / Xtion) calibration:
//  - IR intrinsics from chessboard IR images: IrTo8Bit turns the dim 16-bit IR frames (GRAY16, 10-bit range) into
//    8-bit images the detector handles; the camera is then calibrated as any other (calib/calibrate.h).
//  - color_from_depth from simultaneous IR + colour chessboard views: the stereo calibration (calib/stereo_calibrate.h)
//    with the IR camera as "left" and the colour camera as "right", so right_from_left == color_from_depth.
//  - the IR-vs-depth image offset of structured-light sensors (depth_offset, below);
//  - a depth correction z_true = a + b z + c z^2 fitted from views of a plane whose pose is known (the chessboard,
//    posed by the IR calibration) against the depth the sensor measured on it;
//  - one calibration folder (ir.yaml, color.yaml: ROS camera_info; depth.yaml: the rest).
//
// Depth images: CV_16U millimetres (0 = no value) or CV_32F metres (NaN or 0 = no value). Depth here is the
// Z coordinate in the depth camera's frame (what Kinect / OpenNI report), not the range along the ray.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "stereorig/calib/calibrate.h"
#include "stereorig/calib/stereo_calibrate.h"
#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

// ---- IR images ---------------------------------------------------------------------------------------------
// A robust contrast stretch to 8 bits for corner detection: the `low_percent` and `high_percent` percentiles of
// the image's values map to 0 and 255 (clipped outside). A min-max stretch would let a few hot pixels or the IR
// lamp's reflection squeeze the board into a handful of grey levels; percentiles ignore them. Accepts CV_8U,
// CV_16U (any bit depth: the percentiles find the range) and CV_32F, one channel. A flat image gives all zeros.
// Throws InvalidArgument for other types, an empty image or percentiles outside 0 <= low < high <= 100.
cv::Mat IrTo8Bit(const cv::Mat& ir, double low_percent = 0.5, double high_percent = 99.5);

// ---- depth correction ----------------------------------------------------------------------------------------
// z_true = a + b z + c z^2 (metres), applied to the measured depth z. Why a quadratic: a structured-light sensor
// measures disparity, 1/Z = 1/Z0 + d / (f b); errors in its factory f b or Z0 act linearly on 1/Z, which gives
// z_true = alpha z / (1 - beta z) = alpha z (1 + beta z + ...): an offset-and-scale model catches the scale only,
// the quadratic term the leading curvature (Khoshelham & Oude Elberink 2012; Herrera et al. 2012 model the same
// distortion in disparity space). degree 1 keeps c = 0.
struct DepthCorrection {
  double a = 0.0;  // metres
  double b = 1.0;
  double c = 0.0;  // 1/metres
  double operator()(double z) const { return a + z * (b + z * c); }
  bool IsIdentity() const { return a == 0.0 && b == 1.0 && c == 0.0; }
  bool operator==(const DepthCorrection& o) const { return a == o.a && b == o.b && c == o.c; }
};

struct DepthCorrectionOptions {
  int degree = 2;             // 1: z_true = a + b z; 2: + c z^2
  double reject_sigma = 3.0;  // > 0: drop samples whose residual exceeds this many robust sigmas, re-fit (mixed
                              // pixels at the board's border, flying pixels); 0 keeps every sample
  int max_rejection_passes = 5;
};

struct DepthCorrectionFit {
  DepthCorrection correction;
  int degree = 2;
  std::size_t samples = 0;  // used (after rejection)
  std::size_t rejected = 0;
  double rms_before = 0;        // sqrt(mean (z_true - z)^2) over the used samples, metres
  double rms_after = 0;         // sqrt(mean (z_true - correction(z))^2): the fit's residual, metres
  double z_min = 0, z_max = 0;  // measured-depth range the fit saw (extrapolate beyond it with care)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (a, b, c); zero row/col for c when degree == 1
  // Per plane view (FitDepthCorrectionFromPlanes only; empty for the sample fit): samples used, median true
  // depth, mean (z_true - z) before and after the correction, RMS after.
  std::vector<std::size_t> view_samples;
  std::vector<double> view_distance, view_bias_before, view_bias_after, view_rms_after;
};

// Least squares (Eigen, QR on a scaled design) of z_true against z_measured over n samples (metres). Throws
// InvalidArgument for non-finite or non-positive values or a bad degree, CalibrationError when the samples cannot
// determine the model (fewer than degree + 2 samples, or fewer than degree + 1 distinct depths).
DepthCorrectionFit FitDepthCorrection(const double* z_measured, const double* z_true, std::size_t n,
                                      const DepthCorrectionOptions& options = {});

// The plane of a chessboard in one depth view: its pose in the IR camera frame (the IR calibration's
// cam_from_board) and the board-frame rectangle (metres, z = 0) over which the depth image is compared.
struct PlaneView {
  cv::Mat depth;  // CV_16U mm or CV_32F m, the depth camera's size
  Rigid3d ir_from_board;
  Eigen::Vector2d region_min = Eigen::Vector2d::Zero();  // board frame, metres
  Eigen::Vector2d region_max = Eigen::Vector2d::Zero();
};

// For every valid depth pixel whose ray (the depth camera = IR model shifted by depth_offset) meets the plane
// inside the region: z_true = the plane's Z along that ray; then FitDepthCorrection over all views. Pixels of
// views whose plane the ray does not meet in front of the camera are skipped. Throws InvalidArgument naming
// `views[i]` for a bad image or region, CalibrationError when too few samples remain.
DepthCorrectionFit FitDepthCorrectionFromPlanes(const std::vector<PlaneView>& views, const CameraModel& ir,
                                                const Eigen::Vector2d& depth_offset = Eigen::Vector2d::Zero(),
                                                const DepthCorrectionOptions& options = {});

// The corrected depth image, same type: CV_16U mm (0 stays 0, rounded, clipped to 1..65535 mm; a value the
// correction sends to <= 0 becomes 0) or CV_32F m (NaN and 0 become NaN, corrected values <= 0 become NaN).
cv::Mat ApplyDepthCorrection(const cv::Mat& depth, const DepthCorrection& correction);

// ---- the depth camera ----------------------------------------------------------------------------------------
// depth_offset (dx, dy), pixels: the depth image is the IR image shifted by it, i.e. what IR pixel (x, y) sees
// appears in the depth image at (x + dx, y + dy); depth pixel (u, v) lies on the ray of IR pixel (u - dx, v - dy).
// Kinect v1: about (-4.8, -3.9) (Smisek, Jancosek & Pajdla 2011); 0 for sensors that register it themselves.
// Since a pixel shift equals a principal-point shift for every model here, DepthModel() is the IR model with
// cx + dx, cy + dy: use it to unproject depth images.
struct DepthCameraCalibration {
  CameraModel ir;
  CameraModel color;
  Rigid3d color_from_depth;  // IR/depth camera frame -> colour camera frame (metres)
  Eigen::Vector2d depth_offset = Eigen::Vector2d::Zero();
  DepthCorrection correction;  // identity unless fitted

  CameraModel DepthModel() const;
  bool operator==(const DepthCameraCalibration& o) const {
    return ir == o.ir && color == o.color && color_from_depth.R == o.color_from_depth.R &&
           color_from_depth.t == o.color_from_depth.t && depth_offset == o.depth_offset && correction == o.correction;
  }
};

struct DepthCalibrateOptions {
  CalibrateOptions ir;            // mono calibration of the IR camera (model, fixes, ...)
  CalibrateOptions color;         // of the colour camera
  StereoCalibrateOptions stereo;  // the joint step; its left/right options are taken from ir/color above
  Eigen::Vector2d depth_offset = Eigen::Vector2d::Zero();
};

struct DepthCameraCalibrationResult {
  DepthCameraCalibration calibration;
  CameraCalibrationResult ir, color;  // the mono calibrations (all views of each camera)
  StereoCalibrationResult stereo;     // the joint IR + colour step: left = IR, right = colour
};

// From corner detections: ir_object/ir_points are the IR views, color_object/color_points the colour views, and
// pairs[k] = (i, j) says IR view i and colour view j were taken at the same time. Each camera is calibrated from
// all its views, then the pairs jointly (common corners; the object points of both views must agree on them).
// The two cameras may differ in image size. Throws CalibrationError / InvalidArgument as the calls it makes.
DepthCameraCalibrationResult CalibrateDepthCamera(const std::vector<std::vector<Eigen::Vector3d>>& ir_object,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& ir_points,
                                                  int ir_width, int ir_height,
                                                  const std::vector<std::vector<Eigen::Vector3d>>& color_object,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& color_points,
                                                  int color_width, int color_height,
                                                  const std::vector<std::pair<int, int>>& pairs,
                                                  const DepthCalibrateOptions& options = {});

// StereoCalibrate with ir as left and color as right, allowing different image sizes (the stereo solver only
// checks sizes; they carry no information for it). right_from_left of the result is color_from_depth.
StereoCalibrationResult StereoCalibrateDepthColor(const std::vector<std::vector<Eigen::Vector3d>>& object_points,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& ir_points,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& color_points,
                                                  const CameraModel& ir, const CameraModel& color,
                                                  const StereoCalibrateOptions& options = {});

// ---- files ---------------------------------------------------------------------------------------------------
// A calibration folder: `dir`/ir.yaml and `dir`/color.yaml (ROS camera_info, readable by every ROS tool and by
// LoadCamera) and `dir`/depth.yaml (names of the two camera files, color_from_depth as a 3x3 rotation and a
// translation in metres, depth_offset, the depth correction). Creates `dir` if needed. Doubles are written with
// 17 digits, so a round trip is exact. LoadDepthCalibration takes the folder or its depth.yaml; every problem is
// a FormatError naming file and key.
void SaveDepthCalibration(const DepthCameraCalibration& calibration, const std::string& dir);
DepthCameraCalibration LoadDepthCalibration(const std::string& path);

}  // namespace stereorig
