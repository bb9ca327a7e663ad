// ReprojectImageTo3D against OpenCV's cv::reprojectImageTo3D.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>

#include "stereorig/core/error.h"
#include "stereorig/stereo/reproject.h"

namespace stereorig {
namespace {

TEST(Reproject, MatchesOpenCV) {
  // Q of a rectified pair as cv::stereoRectify writes it: f = 700, cx = 320.5, cy = 240.2, baseline 0.12 m.
  Eigen::Matrix4d Q;
  Q << 1, 0, 0, -320.5, 0, 1, 0, -240.2, 0, 0, 0, 700, 0, 0, 1 / 0.12, 0;
  cv::Mat d(48, 64, CV_32F);
  cv::RNG(3).fill(d, cv::RNG::UNIFORM, 1.0, 60.0);
  d.at<float>(5, 7) = NAN;
  const cv::Mat ours = ReprojectImageTo3D(d, Q);
  cv::Mat Qcv(4, 4, CV_64F), theirs;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Qcv.at<double>(i, j) = Q(i, j);
  cv::reprojectImageTo3D(d, theirs, Qcv, false, CV_32F);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const cv::Vec3f a = ours.at<cv::Vec3f>(y, x), b = theirs.at<cv::Vec3f>(y, x);
      if (y == 5 && x == 7) {
        EXPECT_TRUE(std::isnan(a[0]) && std::isnan(a[1]) && std::isnan(a[2]));
        continue;
      }
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-5 * (1 + std::abs(b[k])));
    }
}

TEST(Reproject, Fixed16AndErrors) {
  Eigen::Matrix4d Q = Eigen::Matrix4d::Identity();
  Q(2, 2) = 0.0;  // Z = 1, W = d
  Q(2, 3) = 1.0;
  Q(3, 2) = 1.0;
  Q(3, 3) = 0.0;
  cv::Mat f(2, 2, CV_16S, cv::Scalar(32));  // d = 2
  f.at<int16_t>(1, 1) = -16;                // OpenCV's invalid value for min_disparity 0
  f.at<int16_t>(0, 1) = 0;                  // d = 0: W = 0, a point at infinity -> NaN
  const cv::Mat p = ReprojectImageTo3D(f, Q);
  EXPECT_FLOAT_EQ(p.at<cv::Vec3f>(0, 0)[2], 0.5f);  // Z = 1 / d
  EXPECT_TRUE(std::isnan(p.at<cv::Vec3f>(1, 1)[0]));
  EXPECT_TRUE(std::isnan(p.at<cv::Vec3f>(0, 1)[0]));
  EXPECT_THROW(ReprojectImageTo3D(cv::Mat(2, 2, CV_8U), Q), InvalidArgument);
  Q(0, 0) = NAN;
  EXPECT_THROW(ReprojectImageTo3D(f, Q), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
