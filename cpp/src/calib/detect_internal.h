#pragma once
// Internal: the pieces of Detect() shared by the chessboard and ChArUco paths.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "corner_refine.h"
#include "stereorig/calib/detect.h"

namespace stereorig::calib_internal {

// The image as the detectors and the refiner want it: 8-bit grey (min-max stretched when 16-bit or float)
// and float grey on a 0..255 scale.
struct GreyImages {
  cv::Mat grey8;
  cv::Mat grey32;
};
GreyImages PrepareGrey(const cv::Mat& image);

// Throws InvalidArgument naming the first bad DetectOptions field.
void ValidateOptions(const DetectOptions& options);

// Window radii from the local apparent square size: clamp(fraction * size, min, max) per corner.
std::vector<double> WindowRadii(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& ids, int cols,
                                int rows, double fraction, const DetectOptions& options);

// Refines a detection's points in place (symmetry refiner) and fills its sigma.
void RefineDetection(const RefineImage& image, Detection& detection, const std::vector<double>& radii,
                     const DetectOptions& options);

// The chessboard as each OpenCV detector found it, already in canonical order (unrefined).
struct ChessboardCandidate {
  std::string method;  // "sb" or "classic"
  std::vector<Eigen::Vector2d> points;
  std::string note;
};
std::vector<ChessboardCandidate> FindChessboardCandidates(const GreyImages& grey, const Target& target,
                                                          const DetectOptions& options);

Detection DetectChessboard(const GreyImages& grey, const Target& target, const DetectOptions& options);
Detection DetectCharuco(const GreyImages& grey, const Target& target, const DetectOptions& options);

}  // namespace stereorig::calib_internal
