// The speckle decoder's local contrast normalization against the same definition written with OpenCV's
// box filters and per-element float operations.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <string>

#include "depth/structured_light/local_contrast.h"

namespace {

using stereorig::speckle_detail::NormalizeContrast;

// (I - mean) / (std + eps) * 40 + 128 over window x window, BORDER_REFLECT, rounded and saturated.
cv::Mat OpenCVContrast(const cv::Mat& image, int window, double eps) {
  cv::Mat f, mean, mean_sq, sd, out;
  image.convertTo(f, CV_64F);
  const cv::Size k(window, window);
  cv::boxFilter(f, mean, CV_64F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::boxFilter(f.mul(f), mean_sq, CV_64F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::max(mean_sq - mean.mul(mean), 0.0, sd);
  cv::sqrt(sd, sd);
  cv::divide(f - mean, sd + eps, f, 40.0);
  f.convertTo(out, CV_8U, 1.0, 128.0);
  return out;
}

cv::Mat Speckles(int w, int h, int type, unsigned seed) {
  cv::Mat noise(h, w, CV_32F), img;
  cv::RNG(seed).fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(3, 3), 0.8);
  // Speckles on a horizontal brightness ramp, plus a flat dark band (no contrast at all).
  const double top = type == CV_8UC1 ? 255.0 : 4095.0;
  cv::Mat ramp(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) ramp.at<float>(y, x) = static_cast<float>(0.2 + 0.8 * x / std::max(1, w - 1));
  cv::Mat v = noise.mul(ramp) * top;
  v.rowRange(h / 3, h / 3 + std::max(1, h / 6)).setTo(0.1 * top);
  v.convertTo(img, type);
  return img;
}

TEST(LocalContrast, MatchesOpenCVDefinition) {
  struct Case {
    int w, h, type, window;
    double eps;
  };
  const Case cases[] = {{640, 480, CV_8UC1, 15, 2.0}, {97, 61, CV_8UC1, 3, 0.5}, {80, 50, CV_16UC1, 15, 512.0},
                        {33, 40, CV_16UC1, 9, 16.0},  {10, 7, CV_8UC1, 15, 2.0}, {1, 20, CV_8UC1, 5, 2.0}};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " window " + std::to_string(c.window));
    const cv::Mat img = Speckles(c.w, c.h, c.type, 3 + c.w);
    const cv::Mat ours = NormalizeContrast(img, c.window, c.eps), theirs = OpenCVContrast(img, c.window, c.eps);
    cv::Mat diff;
    cv::absdiff(ours, theirs, diff);
    double worst = 0;
    cv::minMaxLoc(diff, nullptr, &worst);
    EXPECT_LE(worst, 1.0);  // float against double rounding, at a rounding boundary
    EXPECT_GE(cv::countNonZero(diff == 0), 0.995 * static_cast<double>(img.total()));
    // A real contrast range, not a constant image.
    double lo = 0, hi = 0;
    cv::minMaxLoc(ours, &lo, &hi);
    if (c.w > 1) EXPECT_GT(hi - lo, 60.0);
  }
}

TEST(LocalContrast, SameBytesForEveryThreadCount) {
  const cv::Mat img = Speckles(320, 240, CV_8UC1, 9);
  const cv::Mat one = NormalizeContrast(img, 15, 2.0, 1);
  for (int threads : {2, 3, 8}) EXPECT_EQ(cv::norm(NormalizeContrast(img, 15, 2.0, threads), one, cv::NORM_INF), 0.0);
}

}  // namespace
