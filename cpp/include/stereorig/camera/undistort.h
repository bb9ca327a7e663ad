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
cv::Mat Undistort(const CameraModel& camera, const cv::Mat& image, const Eigen::Matrix3d* new_K = nullptr);

// Like cv::getOptimalNewCameraMatrix: alpha = 0 keeps only valid pixels, alpha = 1 keeps every source
// pixel; new_size defaults to the camera's size. `valid_roi` (optional) receives the all-valid rectangle.
Eigen::Matrix3d OptimalNewK(const CameraModel& camera, double alpha, cv::Size new_size = cv::Size(),
                            cv::Rect* valid_roi = nullptr);

}  // namespace stereorig
