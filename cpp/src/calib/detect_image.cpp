// Detect(): image checks and conversion, then the target's detector; RefineCorners() for outside corners.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

#include "detect_internal.h"
#include "grid_geometry.h"
#include "stereorig/calib/detect.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace calib_internal {

GreyImages PrepareGrey(const cv::Mat& image) {
  Require(!image.empty(), "image", "a non-empty image");
  Require(image.channels() == 1 || image.channels() == 3 || image.channels() == 4, "image",
          "1, 3 or 4 channels, got " + std::to_string(image.channels()));
  Require(image.depth() == CV_8U || image.depth() == CV_16U || image.depth() == CV_32F, "image",
          "8-bit, 16-bit or float32 pixels");
  GreyImages g;
  g.grey32 = ToGreyFloat(image);
  if (image.depth() == CV_8U) {
    g.grey32.convertTo(g.grey8, CV_8U);
  } else {
    // 16-bit sensors often fill 10 or 12 bits only: stretch what is there to the detectors' 0..255.
    double lo = 0, hi = 0;
    cv::minMaxLoc(g.grey32, &lo, &hi);
    const double scale = hi > lo ? 255.0 / (hi - lo) : 1.0;
    g.grey32.convertTo(g.grey32, CV_32F, scale, -lo * scale);
    g.grey32.convertTo(g.grey8, CV_8U);
  }
  return g;
}

std::vector<double> WindowRadii(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& ids, int cols,
                                int rows, double fraction, const DetectOptions& options) {
  const std::vector<double> size = LocalSquareSize(points, ids, cols, rows);
  std::vector<double> radii(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    const double r = std::isfinite(size[k]) ? fraction * size[k] : options.max_window_radius;
    radii[k] = std::clamp(r, options.min_window_radius, options.max_window_radius);
  }
  return radii;
}

void RefineDetection(const RefineImage& image, Detection& detection, const std::vector<double>& radii,
                     const DetectOptions& options) {
  RefineSettings settings;
  settings.max_iterations = options.max_iterations;
  settings.tolerance = options.tolerance;
  detection.sigma = Refine(image, detection.points, radii, settings);
}

void ValidateOptions(const DetectOptions& options) {
  Require(options.window_fraction > 0.0 && options.window_fraction <= 1.0, "options.window_fraction",
          "a fraction of the square size in (0, 1]");
  Require(options.min_window_radius >= 1.5 && options.max_window_radius >= options.min_window_radius,
          "options.min_window_radius/max_window_radius", "1.5 <= min <= max (pixels)");
  Require(options.max_iterations > 0, "options.max_iterations", "> 0");
  Require(options.tolerance > 0.0, "options.tolerance", "> 0 (pixels)");
  Require(options.use_sb || options.use_classic, "options.use_sb/use_classic", "at least one chessboard detector");
  Require(options.max_search_side >= 320, "options.max_search_side", ">= 320 (pixels)");
}

}  // namespace calib_internal

Detection Detect(const cv::Mat& image, const Target& target, const DetectOptions& options) {
  target.Validate();
  calib_internal::ValidateOptions(options);
  const calib_internal::GreyImages grey = calib_internal::PrepareGrey(image);
  return target.kind == TargetKind::kCharuco ? calib_internal::DetectCharuco(grey, target, options)
                                             : calib_internal::DetectChessboard(grey, target, options);
}

std::vector<double> RefineCorners(const cv::Mat& image, std::vector<Eigen::Vector2d>& points,
                                  const std::vector<double>& half_windows, const DetectOptions& options) {
  Require(half_windows.size() == points.size(), "half_windows", "one radius per point");
  for (double r : half_windows) Require(std::isfinite(r) && r >= 1.0, "half_windows", "radii >= 1 pixel");
  const calib_internal::GreyImages grey = calib_internal::PrepareGrey(image);
  const calib_internal::RefineImage prepared =
      calib_internal::PrepareRefineImage(grey.grey32, calib_internal::RefineSettings{}.presmooth_sigma);
  Detection d;
  d.points = points;
  calib_internal::RefineDetection(prepared, d, half_windows, options);
  points = d.points;
  return d.sigma;
}

}  // namespace stereorig
