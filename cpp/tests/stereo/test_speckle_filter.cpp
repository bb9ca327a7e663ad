// The matchers' speckle filter against OpenCV's (cv::filterSpeckles), on random piecewise disparity maps with
// holes, for several thread counts.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "stereo/match_common.h"

namespace {

using stereorig::stereo_detail::FilterSpeckles;

// Integer disparities in blobs of varied size (a coarse random field, upsampled) with noise steps and holes.
cv::Mat RandomDisparity(int w, int h, unsigned seed) {
  std::mt19937 gen(seed);
  cv::Mat d(h, w, CV_32FC1);
  const int cell = 2 + static_cast<int>(gen() % 6);
  std::vector<float> coarse(static_cast<size_t>((w / cell + 1) * (h / cell + 1)));
  for (float& v : coarse) v = static_cast<float>(gen() % 12);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float v = coarse[static_cast<size_t>((y / cell) * (w / cell + 1) + x / cell)];
      const unsigned r = gen() % 100;
      if (r < 10)
        v = std::numeric_limits<float>::quiet_NaN();
      else if (r < 20)
        v += static_cast<float>(gen() % 3);  // steps of 0..2: joined or not with range 1
      d.at<float>(y, x) = v;
    }
  return d;
}

TEST(SpeckleFilter, MatchesOpenCVFilterSpeckles) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const int w = 20 + static_cast<int>(seed * 37 % 200), h = 10 + static_cast<int>(seed * 53 % 150);
    const cv::Mat d = RandomDisparity(w, h, seed);
    const int size = 1 + static_cast<int>(seed * 7 % 40);
    const double range = seed % 3 == 0 ? 0.0 : 1.0;
    // OpenCV: 16-bit, holes as newVal; it removes regions of at most maxSpeckleSize pixels, we of fewer than
    // `size` pixels.
    constexpr int16_t kHole = -100;
    cv::Mat cvd(h, w, CV_16SC1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float v = d.at<float>(y, x);
        cvd.at<int16_t>(y, x) = std::isnan(v) ? kHole : static_cast<int16_t>(v);
      }
    cv::filterSpeckles(cvd, kHole, size - 1, range);
    for (int threads : {1, 2, 3}) {
      cv::Mat ours = d.clone();
      FilterSpeckles(&ours, size, range, threads);
      int differ = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const bool hole_ours = std::isnan(ours.at<float>(y, x)), hole_cv = cvd.at<int16_t>(y, x) == kHole;
          differ += hole_ours != hole_cv;
        }
      EXPECT_EQ(differ, 0) << "seed " << seed << " threads " << threads;
    }
    // The filter has work to do in these maps: it removes something, and keeps something.
    cv::Mat ours = d.clone();
    FilterSpeckles(&ours, size, range, 1);
    auto holes = [](const cv::Mat& m) {
      int n = 0;
      for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x) n += std::isnan(m.at<float>(y, x));
      return n;
    };
    const int holes_before = holes(d), holes_after = holes(ours);
    EXPECT_GT(holes_after, holes_before) << "seed " << seed;
    if (range > 0 && size < 30) EXPECT_LT(holes_after, w * h) << "seed " << seed;
  }
}

}  // namespace
