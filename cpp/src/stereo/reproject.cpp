#include "stereorig/stereo/reproject.h"

#include <cmath>
#include <limits>

#include "stereorig/core/error.h"

namespace stereorig {

cv::Mat ReprojectImageTo3D(const cv::Mat& disparity, const Eigen::Matrix4d& Q, int invalid_fixed16) {
  Require(
      !disparity.empty() && disparity.channels() == 1 && (disparity.depth() == CV_32F || disparity.depth() == CV_16S),
      "disparity", "expected a non-empty CV_32FC1 or CV_16SC1 image, got " + cv::typeToString(disparity.type()));
  Require(Q.allFinite(), "Q", "expected a finite 4x4 matrix");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(disparity.size(), CV_32FC3);
  for (int y = 0; y < disparity.rows; ++y) {
    cv::Vec3f* o = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      double d;
      if (disparity.depth() == CV_32F) {
        d = disparity.at<float>(y, x);
      } else {
        const int v = disparity.at<int16_t>(y, x);
        d = v == invalid_fixed16 ? std::nan("") : v / 16.0;
      }
      const Eigen::Vector4d p = Q * Eigen::Vector4d(x, y, d, 1.0);
      if (!std::isfinite(d) || !std::isfinite(p[3]) || p[3] == 0.0) {
        o[x] = cv::Vec3f(nan, nan, nan);
        continue;
      }
      o[x] =
          cv::Vec3f(static_cast<float>(p[0] / p[3]), static_cast<float>(p[1] / p[3]), static_cast<float>(p[2] / p[3]));
    }
  }
  return out;
}

}  // namespace stereorig
