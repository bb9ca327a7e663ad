#pragma once
// Ground-truth scores of a disparity map, Middlebury style, shared by the stereo tests and bench_sgm.
// Only pixels with known ground truth count; an invalid (NaN) output pixel counts as bad.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

namespace stereorig::eval {

struct Scores {
  double bad1 = 0, bad2 = 0;  // fraction of GT pixels with no value or |d - gt| > 1 (2) px
  double density = 0;         // fraction of GT pixels with a value
  double avg_error = 0;       // mean |d - gt| over GT pixels with a value
  double bad2_valid = 0;      // fraction of GT pixels with a value whose |d - gt| > 2 px
};

// disparity: CV_32F with NaN invalid; gt: CV_32F in pixels, 0 = unknown.
inline Scores Score(const cv::Mat& disparity, const cv::Mat& gt) {
  long n = 0, valid = 0, bad1 = 0, bad2 = 0, bad2v = 0;
  double err = 0;
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) {
      const float g = gt.at<float>(y, x);
      if (!(g > 0)) continue;
      ++n;
      const float d = disparity.at<float>(y, x);
      if (!std::isfinite(d)) {
        ++bad1, ++bad2;
        continue;
      }
      ++valid;
      const double e = std::abs(d - g);
      err += e;
      bad1 += e > 1.0;
      bad2 += e > 2.0;
      bad2v += e > 2.0;
    }
  Scores s;
  if (n == 0) return s;
  s.bad1 = double(bad1) / n;
  s.bad2 = double(bad2) / n;
  s.density = double(valid) / n;
  s.avg_error = valid ? err / valid : 0;
  s.bad2_valid = valid ? double(bad2v) / valid : 0;
  return s;
}

struct Pair {
  std::string name;
  cv::Mat left, right;  // RGB (as stereorig::ImRead) or BGR; the matchers take either channel order the same way
  cv::Mat gt;           // CV_32F pixels, 0 unknown
  int num_disparities;
};

// Middlebury 2003 quarter-size teddy / cones: disp2.pgm = 4 x disparity.
inline Pair LoadMiddlebury2003(const std::string& dir, const std::string& name) {
  Pair p;
  p.name = name;
  p.left = cv::imread(dir + "/" + name + "/left.png", cv::IMREAD_COLOR);
  p.right = cv::imread(dir + "/" + name + "/right.png", cv::IMREAD_COLOR);
  cv::Mat g = cv::imread(dir + "/" + name + "/disp2.pgm", cv::IMREAD_UNCHANGED);
  if (!g.empty()) g.convertTo(p.gt, CV_32F, 0.25);
  p.num_disparities = 64;
  return p;
}

// opencv-doc's Aloe at half size (641x555; GT halved, 128 disparities cover its 0..105.5 px).
inline Pair LoadAloeHalf(const std::string& opencv_data) {
  Pair p;
  p.name = "aloe/2";
  cv::Mat l = cv::imread(opencv_data + "/aloeL.jpg", cv::IMREAD_COLOR);
  cv::Mat r = cv::imread(opencv_data + "/aloeR.jpg", cv::IMREAD_COLOR);
  cv::Mat g = cv::imread(opencv_data + "/aloeGT.png", cv::IMREAD_UNCHANGED);
  if (l.empty() || r.empty() || g.empty()) return p;
  cv::resize(l, p.left, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::resize(r, p.right, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  // Nearest GT sample at each half-size pixel centre (no averaging across depth edges), halved.
  cv::Mat g32;
  g.convertTo(g32, CV_32F);
  p.gt.create(p.left.size(), CV_32F);
  for (int y = 0; y < p.gt.rows; ++y)
    for (int x = 0; x < p.gt.cols; ++x)
      p.gt.at<float>(y, x) = 0.5f * g32.at<float>(std::min(2 * y, g.rows - 1), std::min(2 * x, g.cols - 1));
  p.num_disparities = 128;
  return p;
}

}  // namespace stereorig::eval
