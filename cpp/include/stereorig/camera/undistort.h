#pragma once
// Undistortion and rectification of images (OpenCV types: this header is for users who have images).
#include <opencv2/core.hpp>

#include "stereorig/camera/camera_model.h"

namespace stereorig {

// Float32 maps (CV_32FC1) like cv::initUndistortRectifyMap: for each pixel (u, v) of the new image,
// map_x/map_y hold where it is found in the distorted image: ray = R^-1 new_K^-1 (u v 1)^T, projected by
// `camera`. Only new_K's left 3x3 is used (a ROS P may be passed). Pixels whose ray points backwards get
// -1 (outside every image, so cv::remap fills them with the border value).
void UndistortRectifyMap(const CameraModel& camera, const Eigen::Matrix3d& R, const Eigen::Matrix3d& new_K,
                         cv::Size new_size, cv::Mat* map_x, cv::Mat* map_y);

// Undistorted image (bilinear); new_K defaults to camera.K(). Any depth/channels cv::remap supports.
// Builds the maps on every call: for a stream of frames keep an Undistorter instead.
cv::Mat Undistort(const CameraModel& camera, const cv::Mat& image, const Eigen::Matrix3d* new_K = nullptr);

// Undistortion (and rectification) maps built once, applied to every frame: the thing to keep in a camera
// pipeline. Frames are remapped bilinearly through OpenCV's fixed-point maps (1/32 px, exactly what cv::remap
// does internally with float maps, without converting them on every call).
class Undistorter {
 public:
  // new_K: the camera matrix of the output (a ROS P's left 3x3 also fits); R: rectification rotation.
  Undistorter(const CameraModel& camera, const Eigen::Matrix3d& R, const Eigen::Matrix3d& new_K, cv::Size new_size);

  // The undistorted frame; the frame must have the camera's size (when it has one).
  cv::Mat operator()(const cv::Mat& image) const;

  const cv::Mat& map_x() const { return map_x_; }  // CV_32FC1
  const cv::Mat& map_y() const { return map_y_; }  // CV_32FC1
  const Eigen::Matrix3d& new_K() const { return new_K_; }
  cv::Size new_size() const { return new_size_; }
  const CameraModel& camera() const { return camera_; }

 private:
  CameraModel camera_;
  Eigen::Matrix3d new_K_;
  cv::Size new_size_;
  cv::Mat map_x_, map_y_;       // float maps, as cv::initUndistortRectifyMap
  cv::Mat fixed_xy_, fixed_a_;  // the same as CV_16SC2 + CV_16UC1 for remap
};

// Like cv::getOptimalNewCameraMatrix: alpha = 0 keeps only valid pixels, alpha = 1 keeps every source
// pixel; new_size defaults to the camera's size. `valid_roi` (optional) receives the all-valid rectangle.
Eigen::Matrix3d OptimalNewK(const CameraModel& camera, double alpha, cv::Size new_size = cv::Size(),
                            cv::Rect* valid_roi = nullptr);

}  // namespace stereorig
