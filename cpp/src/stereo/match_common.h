#pragma once
// What the SGM and block matchers share: input checks and grey conversion, deterministic row parallelism,
// and the post-processing after the winner-take-all (uniqueness, left-right check, sub-pixel, speckles,
// hole filling, output maps).
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>

#include "stereo/sgm/kernels.h"
#include "stereorig/core/parallel.h"
#include "stereorig/stereo/sgm.h"

namespace stereorig::stereo_detail {

// Throws InvalidArgument naming the option when a shared option is out of range.
void CheckMatchOptions(const StereoMatchOptions& o);
// Throws InvalidArgument naming "left"/"right" unless both are non-empty, same size and type, CV_8U/CV_16U,
// 1 or 3 channels; and naming min_disparity if no pixel can have a disparity in the range.
void CheckPair(const cv::Mat& left, const cv::Mat& right, const StereoMatchOptions& o);

// Single-channel CV_16U grey (integer BT.601 weights for RGB, rounded).
cv::Mat ToGrey16(const cv::Mat& image);
// The bit shift that brings both grey images into 8 bits (0 for 8-bit input).
int Grey8Shift(const cv::Mat& grey16_left, const cv::Mat& grey16_right, int depth);
cv::Mat ToGrey8(const cv::Mat& grey16, int shift);
// The 8-bit grey images the matchers work on (ToGrey8 with Grey8Shift); a CV_8UC1 input is used as it is, no
// copy. With grey16_* given, also the 16-bit grey images of 16-bit inputs (left empty for 8-bit ones).
void GreyImages(const cv::Mat& left, const cv::Mat& right, cv::Mat* grey8_left, cv::Mat* grey8_right,
                cv::Mat* grey16_left = nullptr, cv::Mat* grey16_right = nullptr);

// Sub-pixel correction of an integer disparity at (x, y) from the 8-bit grey images: one Gauss-Newton step on
// the intensity differences in a (2 kSubpixelRadius + 1) x (2 kSubpixelRows + 1) window, or kNoRefinement.
constexpr int kSubpixelRadius = 2;  // columns each side
constexpr int kSubpixelRows = 1;    // rows each side
constexpr float kNoRefinement = 1e9f;
float RefineSubpixel(const cv::Mat& grey_left, const cv::Mat& grey_right, int x, int y, int disparity);
// Disparity and confidence (null: not wanted) of row y from its winner-take-all (invalid = NaN / 0):
// uniqueness, left-right check, then sub-pixel: RefineSubpixel when it moves by at most 1 px, else a parabola
// through the costs.
void FinalizeRow(const sgm::WtaPixel* wta, const int16_t* right_best, int width, int y, const cv::Mat& grey_left,
                 const cv::Mat& grey_right, const StereoMatchOptions& o, float* disparity, float* confidence);
// Speckle filter, hole filling and the optional outputs, from the row results.
StereoResult FinishResult(cv::Mat disparity, cv::Mat confidence, int outputs, const StereoMatchOptions& o);

// Regions (4-connected, neighbours within `range`) smaller than `size` pixels become NaN. Same result for
// any thread count.
void FilterSpeckles(cv::Mat* disparity, int size, double range, int threads = 1);
// Every NaN pixel gets the smaller (background) of the nearest valid values to its left and right in its row;
// rows with no valid pixel then take the nearest filled row.
void FillFromBackground(cv::Mat* disparity, int threads = 1);

inline int RoundUp(int v, int m) { return (v + m - 1) / m * m; }
// The first 64-byte aligned address at or after p (buffers are allocated 64 bytes longer).
template <typename T>
T* Align64(T* p) {
  return reinterpret_cast<T*>((reinterpret_cast<uintptr_t>(p) + 63) & ~uintptr_t(63));
}

}  // namespace stereorig::stereo_detail
