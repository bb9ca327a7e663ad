#pragma once
// Internal: geometry of a detected corner grid (ids r * cols + c): local square size, a per-image quality
// score, and the canonical corner order of a chessboard.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace stereorig::calib_internal {

// Per corner: the distance (pixels) to the nearest of its 8 grid neighbours that was detected, or to the
// nearest other corner when none was; NaN for a lone corner. This is the apparent square size that bounds
// the refinement window (the nearest other corner is the first thing a window must not reach).
std::vector<double> LocalSquareSize(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& ids, int cols,
                                    int rows);

// The quality used to choose between detectors: RMS over corners of the distance from each corner to its
// prediction by a cubic polynomial in the grid indices (c, r), fitted to the other corners within +-2 rows
// and columns (at least 14 of them). A cubic follows perspective and lens distortion over 4 squares to about
// 0.01 px for boards inside OpenCV's sample images (noise-free projections through left_intrinsics.yml), where
// a local homography leaves 0.3 px of lens curvature; so the residual measures corner noise (0.06-0.12 px on
// those images) and gross misplacements. NaN if no corner qualifies.
double GridResidual(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& ids, int cols, int rows);

// Reorders a full cols x rows grid in OpenCV's row-major detector order into the canonical order:
//  1. handedness: the column direction x the row direction is positive in the image (x right, y down),
//     which is the only orientation a camera seeing the printed side can produce;
//  2. colour parity: the square diagonally inside corner 0 (between corners 0, 1, cols, cols + 1) is dark;
//     this separates the 180-degree turn whenever cols + rows is odd (and 90-degree turns when cols = rows
//     is odd), and is a physical property, so left and right views of a stereo pair agree;
//  3. whatever symmetry remains (cols + rows even) is broken by putting corner 0 nearest the image's top-left
//     (smallest x + y), and `note` says so.
// `grey` is the image the corners came from (any single-channel type).
std::vector<Eigen::Vector2d> CanonicalChessboardOrder(const std::vector<Eigen::Vector2d>& points, int cols, int rows,
                                                      const cv::Mat& grey, std::string* note);

}  // namespace stereorig::calib_internal
