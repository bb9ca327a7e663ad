#pragma once
// Dense stereo matching of a rectified pair: semi-global matching (census cost, 4/5/8 paths) and a simple
// block matcher (SAD), sharing one post-processing chain (uniqueness, left-right check, sub-pixel,
// speckle filter, hole filling from the background side).
//
// Disparity convention (OpenCV's): a left pixel x matches the right pixel x - d, d in
// [min_disparity, min_disparity + num_disparities - 1]. Output is float32 with NaN where there is no value.
// Results are bit-identical for every thread count and SIMD level.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace stereorig {

// What both matchers share: the disparity range and the post-processing.
struct StereoMatchOptions {
  int min_disparity = 0;       // any integer, negative included
  int num_disparities = 64;    // >= 1, any value (no multiple of 16 needed)
  double uniqueness = 0.05;    // invalid when second best (|d - best| > 1) * (1 - uniqueness) < best; 0 = off
  double lr_check = 1.0;       // max |d_left - d_right| in pixels; < 0 turns the left-right check off
  bool subpixel = true;        // refine by a Gauss-Newton step on 5x5 intensity differences (parabola fallback)
  int speckle_size = 100;      // regions smaller than this (pixels) become invalid; 0 = off
  double speckle_range = 1.0;  // neighbours within this many pixels of disparity belong to one region
  bool fill = true;            // fill invalid pixels from the background (smaller disparity) side
  int num_threads = 0;         // 0 = all hardware threads
  std::string simd = "auto";   // "auto" or one of StereoSimdTargets() (tests, benchmarks)
};

struct StereoSGMOptions : StereoMatchOptions {
  int paths = 8;         // 4 (-> <- up down), 5 (+ the two downward diagonals) or 8
  int census_width = 9;  // odd, census_width * census_height <= 65 (9x7 and 5x5 are the usual ones)
  int census_height = 7;
  int intensity_weight = 0;  // 0..64: adds (min(|IL - IR|, intensity_truncation) * weight) / 16 to the cost
  int intensity_truncation = 16;
  int p1 = 7;            // penalty of a 1-pixel disparity change along a path
  int p2 = 100;          // penalty of a larger change (>= p1)
  int p2_gradient = 10;  // > 0: P2 / (1 + |dI| / p2_gradient) along the path, at least p1; 0 = constant
  // Rows per aggregation strip; 0 = as many as fit in 1 GiB of path-cost sums (a 20-Mpixel pair with 256
  // disparities then peaks at about 2 GB). Each strip's vertical and diagonal paths start 48 rows outside it,
  // so smaller strips bound memory further at a small cost in accuracy near strip edges.
  int strip_rows = 0;
};

struct StereoBlockOptions : StereoMatchOptions {
  int block_size = 9;  // odd, 3..15: SAD over a block_size x block_size window
};

// The optional outputs of Compute.
enum StereoOutputFlags { kStereoConfidence = 1, kStereoFixed16 = 2 };

struct StereoResult {
  cv::Mat disparity;   // CV_32FC1, NaN where invalid
  cv::Mat confidence;  // CV_32FC1 in [0, 1]: 1 - best / second best cost; 0 where invalid or filled
  cv::Mat fixed16;     // CV_16SC1, round(16 d), OpenCV's invalid value 16 (min_disparity - 1) where NaN
};

// Semi-global matcher. Inputs: rectified left and right images of the same size and type, CV_8U or CV_16U,
// 1 or 3 channels (RGB; converted to grey with integer BT.601 weights).
class StereoSGM {
 public:
  explicit StereoSGM(const StereoSGMOptions& options = StereoSGMOptions());
  const StereoSGMOptions& options() const { return options_; }
  cv::Mat Compute(const cv::Mat& left, const cv::Mat& right) const;
  StereoResult Compute(const cv::Mat& left, const cv::Mat& right, int outputs) const;

 private:
  struct Workspace;  // buffers kept between calls (a stream of frames re-uses them); copies share it
  StereoSGMOptions options_;
  std::shared_ptr<Workspace> workspace_;
};

// Block matcher (sum of absolute differences over a square window) with the same post-processing.
class StereoBlockMatcher {
 public:
  explicit StereoBlockMatcher(const StereoBlockOptions& options = StereoBlockOptions());
  const StereoBlockOptions& options() const { return options_; }
  cv::Mat Compute(const cv::Mat& left, const cv::Mat& right) const;
  StereoResult Compute(const cv::Mat& left, const cv::Mat& right, int outputs) const;

 private:
  StereoBlockOptions options_;
};

// SIMD code paths this CPU runs, best first (e.g. "avx3_dl", "avx3", "avx2", "sse4", "ssse3"); the last one
// ("scalar" here, Highway's portable target) is the path any compiler builds.
std::vector<std::string> StereoSimdTargets();

}  // namespace stereorig
