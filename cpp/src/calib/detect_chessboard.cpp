// Chessboards: both OpenCV detectors, canonical order, symmetry refinement, and the better of the two.
//
// "Better" is measurable without ground truth: after refinement, each corner is predicted from the other
// corners within two rows and columns by a cubic polynomial in the grid indices (GridResidual), which follows
// perspective and lens distortion that locally; the RMS of corner minus prediction is corner noise plus any
// corner the detector put on the wrong feature or the refiner let slide. The candidate with the lower RMS
// wins; ties go to findChessboardCornersSB (tried first).
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "detect_internal.h"
#include "grid_geometry.h"

namespace stereorig::calib_internal {
namespace {

std::vector<Eigen::Vector2d> ToEigen(const std::vector<cv::Point2f>& corners) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(corners.size());
  for (const auto& c : corners) out.emplace_back(c.x, c.y);
  return out;
}

}  // namespace

std::vector<ChessboardCandidate> FindChessboardCandidates(const GreyImages& grey, const Target& target,
                                                          const DetectOptions& options) {
  const cv::Size pattern(target.cols, target.rows);
  const size_t expected = static_cast<size_t>(target.cols * target.rows);
  // The search image: reduced by the smallest integer factor that brings the longer side to max_search_side.
  const int side = std::max(grey.grey8.cols, grey.grey8.rows);
  const int factor = std::max(1, (side + options.max_search_side - 1) / options.max_search_side);
  cv::Mat search = grey.grey8;
  if (factor > 1)
    cv::resize(grey.grey8, search, cv::Size(grey.grey8.cols / factor, grey.grey8.rows / factor), 0, 0, cv::INTER_AREA);
  std::vector<ChessboardCandidate> out;
  auto add = [&](const char* method, const std::vector<cv::Point2f>& corners) {
    if (corners.size() != expected) return;
    std::vector<Eigen::Vector2d> points = ToEigen(corners);
    // Pixel centres at integers in both images: full = (reduced + 0.5) * factor - 0.5.
    for (auto& p : points) p = (p.array() + 0.5) * factor - 0.5;
    ChessboardCandidate c;
    c.method = method;
    c.points = CanonicalChessboardOrder(points, target.cols, target.rows, grey.grey8, &c.note);
    if (factor > 1) c.note += std::string(c.note.empty() ? "" : "; ") + "found at 1/" + std::to_string(factor);
    out.push_back(std::move(c));
  };
  if (options.use_sb) {
    std::vector<cv::Point2f> corners;
    if (cv::findChessboardCornersSB(search, pattern, corners, cv::CALIB_CB_NORMALIZE_IMAGE)) add("sb", corners);
  }
  // FAST_CHECK: without it the classic detector can spend seconds on a cluttered image with no board
  // (11 s on 640x480 noise here); findChessboardCornersSB stays near 100 ms either way.
  if (options.use_classic) {
    std::vector<cv::Point2f> corners;
    if (cv::findChessboardCorners(
            search, pattern, corners,
            cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK))
      add("classic", corners);
  }
  return out;
}

Detection DetectChessboard(const GreyImages& grey, const Target& target, const DetectOptions& options) {
  Detection best;
  const std::vector<ChessboardCandidate> candidates = FindChessboardCandidates(grey, target, options);
  if (candidates.empty()) {
    best.message =
        "no " + std::to_string(target.cols) + "x" + std::to_string(target.rows) + " chessboard (inner corners) found";
    return best;
  }
  std::vector<int> ids(static_cast<size_t>(target.cols * target.rows));
  std::iota(ids.begin(), ids.end(), 0);
  const RefineImage prepared = PrepareRefineImage(grey.grey32, RefineSettings{}.presmooth_sigma);
  double best_score = INFINITY;
  for (const auto& cand : candidates) {
    Detection d;
    d.found = true;
    d.points = cand.points;
    d.ids = ids;
    d.method = cand.method;
    d.message = cand.note;
    if (options.refine) {
      const std::vector<double> radii =
          WindowRadii(d.points, ids, target.cols, target.rows, options.window_fraction, options);
      RefineDetection(prepared, d, radii, options);
      d.method += "+symmetry";
      // No corner is dropped (calibration wants the full grid); say how many kept the detector's position.
      const auto unrefined = std::count_if(d.sigma.begin(), d.sigma.end(), [](double s) { return std::isnan(s); });
      if (unrefined)
        d.message += std::string(d.message.empty() ? "" : "; ") + std::to_string(unrefined) +
                     " corner(s) kept the detector's position (refinement did not converge)";
    } else {
      d.sigma.assign(d.points.size(), NAN);
    }
    d.grid_residual = GridResidual(d.points, ids, target.cols, target.rows);
    const double score = std::isfinite(d.grid_residual) ? d.grid_residual : 1e9;
    if (score < best_score) {
      best_score = score;
      best = std::move(d);
    }
  }
  return best;
}

}  // namespace stereorig::calib_internal
