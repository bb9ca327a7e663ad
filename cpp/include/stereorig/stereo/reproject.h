#pragma once
// Disparity to 3-D points with the 4x4 reprojection matrix Q of a rectified pair (OpenCV's stereoRectify Q).
#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace stereorig {

// Like cv::reprojectImageTo3D: (X Y Z W)^T = Q (x y d 1)^T, point = (X/W, Y/W, Z/W), as CV_32FC3 of the
// disparity's size. Pixels whose disparity is NaN or infinite, or whose W is 0 (or not finite), get NaN.
// disparity: CV_32FC1 (NaN = invalid), or CV_16SC1 fixed point (value / 16; `invalid_fixed16` = no value).
cv::Mat ReprojectImageTo3D(const cv::Mat& disparity, const Eigen::Matrix4d& Q, int invalid_fixed16 = -16);

}  // namespace stereorig
