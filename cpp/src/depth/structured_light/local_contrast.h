#pragma once
// Local contrast normalization of IR images for the speckle decoder.
#include <opencv2/core.hpp>

namespace stereorig::speckle_detail {

// The largest window (its sums stay in 32 bits).
constexpr int kMaxContrastWindow = 181;

// (I - local mean) / (local standard deviation + eps), scaled by 40 and offset by 128, rounded and saturated to
// 8 bits. Mean and deviation are over window x window pixels (odd), borders reflected (OpenCV's
// BORDER_REFLECT: fedcba|abcdef). image: CV_8UC1 or CV_16UC1; eps in the image's units. Window sums are exact
// integers, so the result does not depend on num_threads (0 = one per hardware thread; row bands, each
// restarting its column sums).
cv::Mat NormalizeContrast(const cv::Mat& image, int window, double eps, int num_threads = 1);

}  // namespace stereorig::speckle_detail
