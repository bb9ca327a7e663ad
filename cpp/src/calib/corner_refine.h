#pragma once
// Internal: sub-pixel corner refiners behind stereorig::RefineCorners. Several methods are kept so the
// benchmark can measure them side by side on the same corners (bench_detect); the library uses kSymmetry.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

namespace stereorig::calib_internal {

enum class RefineMethod {
  kSymmetry,      // point-reflection symmetry of the patch about the corner (Gauss-Newton, Gaussian window)
  kSaddle,        // saddle point of a weighted quadratic fit to the smoothed image, iterated
  kCornerSubPix,  // cv::cornerSubPix with the adaptive window (the baseline, for comparison)
};

struct RefineSettings {
  RefineMethod method = RefineMethod::kSymmetry;
  double presmooth_sigma = 0.0;  // pixels: optional Gaussian pre-filter (symmetric, moves no corner); see .cpp
  double sigma_ratio = 0.5;      // Gaussian window sigma = sigma_ratio * radius (cut at the radius)
  int max_iterations = 30;
  double tolerance = 1e-4;  // pixels
};

// One grey float image (CV_32F, 0..255 scale) prepared once for many corners: smoothed image and gradients.
struct RefineImage {
  cv::Mat smooth, gx, gy;
  cv::Mat raw;  // the unsmoothed grey image (cornerSubPix works on it)
};
RefineImage PrepareRefineImage(const cv::Mat& grey32, double presmooth_sigma);

// Any 8/16-bit grey / RGB / RGBA image -> CV_32F grey on a 0..255 scale.
cv::Mat ToGreyFloat(const cv::Mat& image);

// Refines `points` in place; `radius` is the window radius per point (pixels). A corner whose refinement
// diverges (leaves its window or the image) keeps its start. Returns per-corner sigma (pixels, NaN if unknown).
std::vector<double> Refine(const RefineImage& image, std::vector<Eigen::Vector2d>& points,
                           const std::vector<double>& radius, const RefineSettings& settings);

}  // namespace stereorig::calib_internal
