#pragma once
// The runtime camera: {model id, image size, parameters}, plus the ROS camera_info extras
// (rectification R and projection P) so calibration files round-trip. Depends on Eigen only.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "stereorig/camera/models.h"

namespace stereorig {

using Matrix34d = Eigen::Matrix<double, 3, 4>;

// The largest image side a camera model or an undistortion map accepts (pixels).
inline constexpr int kMaxImageSide = 32768;

// True for a finite orthonormal matrix with det +1, to the 1e-4 that files written with 6-9 digits keep.
bool IsRotation(const Eigen::Matrix3d& R);

class CameraModel {
 public:
  // A 0x0 pinhole with unit focal length; exists so cameras can live in containers.
  CameraModel();
  // params: fx fy cx cy then exactly NumDistortion(model) coefficients.
  CameraModel(ModelId model, int width, int height, std::vector<double> params);
  // From a 3x3 K (zero skew, last row 0 0 1) and distortion in OpenCV order. plumb_bob accepts 0, 4 or 5
  // coefficients (missing ones are zero), the other models exactly their count (pinhole: none).
  static CameraModel FromK(ModelId model, const Eigen::Matrix3d& K, const std::vector<double>& dist, int width,
                           int height);

  ModelId model() const { return model_; }
  const char* model_name() const { return ModelName(model_); }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }
  int num_params() const { return static_cast<int>(params_.size()); }
  double fx() const { return params_[0]; }
  double fy() const { return params_[1]; }
  double cx() const { return params_[2]; }
  double cy() const { return params_[3]; }
  Eigen::Matrix3d K() const;
  std::vector<double> dist() const { return {params_.begin() + 4, params_.end()}; }

  // ROS camera_info's rectification (identity unless set) and projection ([K | 0] unless set).
  const Eigen::Matrix3d& rectification() const { return rectification_; }
  void set_rectification(const Eigen::Matrix3d& R);
  Matrix34d projection() const;
  bool has_projection() const { return projection_.has_value(); }
  void set_projection(const Matrix34d& P);
  void clear_projection() { projection_.reset(); }

  std::string name;  // camera_name in ROS files, camN in Kalibr; may be empty.

  // ---- projection ------------------------------------------------------------------------------
  // Pixel of a camera-frame point; false for points with Z <= 0.
  bool Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv) const;
  // n points (x y z rows) to n pixels (u v rows); NaN rows for points that are not imaged.
  void ProjectMany(const double* points, std::size_t n, double* pixels) const;

  // Jacobians of Project at p_cam: d(uv)/d(point) (2x3) and d(uv)/d(params) (2 x num_params), by
  // automatic differentiation of the same templated model code Ceres uses. False when not imaged.
  bool ProjectJacobians(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv, Eigen::Matrix<double, 2, 3>* d_point,
                        Eigen::MatrixXd* d_params) const;

  // ---- inverse ---------------------------------------------------------------------------------
  // Ray (x, y, 1) of a pixel: Newton's method on the distortion with a convergence test. Returns false
  // when it does not converge, or converges where the distortion folds over (Jacobian not positive):
  // such pixels have no trustworthy ray.
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const;
  // n pixels to n rays with z = 1; NaN rows where Unproject fails. Returns how many failed.
  std::size_t UnprojectMany(const double* pixels, std::size_t n, double* rays) const;

  // Like cv::undistortPoints: each pixel's ray, rotated by R, then projected by P's left 3x3 (OpenCV
  // ignores P's 4th column here too) or, with P == nullptr, left as normalized coordinates. NaN where not
  // invertible. Returns how many failed.
  std::size_t UndistortPoints(const double* pixels, std::size_t n, const Eigen::Matrix3d& R, const Matrix34d* P,
                              double* out) const;

  bool operator==(const CameraModel& other) const;
  bool operator!=(const CameraModel& other) const { return !(*this == other); }

 private:
  ModelId model_ = ModelId::kPinhole;
  int width_ = 0;
  int height_ = 0;
  std::vector<double> params_{1.0, 1.0, 0.0, 0.0};
  Eigen::Matrix3d rectification_ = Eigen::Matrix3d::Identity();
  std::optional<Matrix34d> projection_;
};

}  // namespace stereorig
