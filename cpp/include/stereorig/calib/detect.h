#pragma once
// Corner detection on calibration targets, with stereorig's own sub-pixel refinement.
//
// Chessboards are found by both OpenCV detectors (findChessboardCornersSB and the classic
// findChessboardCorners); each candidate is refined by the same point-symmetry refiner and the one whose
// corners agree best with their local grid is kept (grid_residual below). ChArUco boards are found by OpenCV's aruco
// markers and refined the same way. Corner ids follow Target::ObjectPoints(); see CanonicalOrder below for the stable
// origin.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "stereorig/calib/target.h"

namespace stereorig {

struct DetectOptions {
  bool refine = true;       // sub-pixel refinement (false: the detector's own corners, canonically ordered)
  bool use_sb = true;       // try cv::findChessboardCornersSB
  bool use_classic = true;  // try cv::findChessboardCorners
  // Refinement window radius as a fraction of the local apparent square side at each corner (the distance to
  // the nearest grid neighbour, pixels); the Gaussian weight's sigma is half the radius, cut at the radius.
  // 0.7 was best on OpenCV's left/right sample sets (0.5: +0.005 px calibration RMS; 1.0 reaches the next
  // corner). ChArUco caps it to stay inside the white margin around the markers.
  double window_fraction = 0.7;
  double min_window_radius = 2.5;   // pixels, for tiny boards
  double max_window_radius = 40.0;  // pixels, for huge ones
  int max_iterations = 30;
  double tolerance = 1e-4;  // pixels: stop when the step is smaller
  // Chessboards in larger images are searched for in a copy reduced by an integer factor until its longer side
  // is at most this many pixels, then refined at full resolution. OpenCV's detectors take time superlinear in
  // the image size without a board (a 4000 x 3000 image with none took over 90 s); refinement fixes the
  // position, so the reduction costs no accuracy, only the smallest boards (squares under ~4 px reduced).
  int max_search_side = 1280;
};

struct Detection {
  bool found = false;
  std::vector<Eigen::Vector2d> points;  // pixels (pixel centres at integer coordinates)
  std::vector<int> ids;                 // corner ids into Target::ObjectPoints(), same order as points
  std::string method;                   // "sb", "classic" or "charuco", + "+symmetry" when refined
  std::string message;                  // why nothing was found, or notes (e.g. an unresolved symmetry)
  // Per corner: the refiner's estimate of its 1-sigma position noise from image noise alone (pixels,
  // isotropic; NaN when unrefined). Approximate: 0.6-0.8 x the true error on rendered boards, and blind to
  // systematic errors (JPEG, board flatness), so not a calibration weight.
  std::vector<double> sigma;
  // The per-image quality used to choose between chessboard detectors: RMS distance (pixels) of each corner
  // from its prediction by a cubic polynomial in the grid indices fitted to the corners within two rows and
  // columns (follows perspective and lens distortion; lower is better; NaN if too few neighbours, and for
  // ChArUco).
  double grid_residual = std::numeric_limits<double>::quiet_NaN();
};

// Finds the target in one image: 8-bit, 16-bit or float32, grey, RGB or RGBA (stereorig's RGB channel order;
// 16-bit and float are min-max stretched for OpenCV's detectors). No board -> found = false with a message;
// throws InvalidArgument only for an invalid target or options, or an empty / unsupported image.
Detection Detect(const cv::Mat& image, const Target& target, const DetectOptions& options = {});

// Detect() over many images on `threads` worker threads (0: std::thread::hardware_concurrency()). Never
// throws for an image without a board or an unusable image (found = false, message naming the image index);
// a bad target or options throw before any work. Results are in the order of `images`.
std::vector<Detection> DetectMany(const std::vector<cv::Mat>& images, const Target& target,
                                  const DetectOptions& options = {}, int threads = 0);

// Sub-pixel refinement alone, for corners found elsewhere: `points` are moved in place. `half_windows`
// holds one window radius per point (pixels). Returns each corner's noise sigma estimate (pixels).
std::vector<double> RefineCorners(const cv::Mat& image, std::vector<Eigen::Vector2d>& points,
                                  const std::vector<double>& half_windows, const DetectOptions& options = {});

}  // namespace stereorig
