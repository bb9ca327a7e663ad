#pragma once
// Two-view epipolar geometry of matched pixels: the fundamental matrix (normalized 8-point, 7-point,
// LO-RANSAC with a Sampson threshold), Sampson errors, epipolar lines, the essential matrix and the
// relative pose it holds (four candidates, cheirality test).
//
// Conventions (OpenCV's): `left` are points1 (image 1), `right` are points2 (image 2), and
//   x_right^T F x_left = 0,   x_right_n^T E x_left_n = 0 (normalized coordinates K^-1 x),
// the pose is right_from_left (X_right = R X_left + t), so E = [t]x R and F = K_right^-T E K_left^-1.
// Points are pixels of ideal (undistorted) pinhole cameras: undistort them first.
// Every F and E returned here has unit Frobenius norm unless its comment says otherwise.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "stereorig/camera/rigid3.h"

namespace stereorig {

using Points2d = std::vector<Eigen::Vector2d>;

// ---- Fundamental matrix -------------------------------------------------------------------------------

// Normalized 8-point algorithm (Hartley 1997): each image's points moved to zero mean and mean distance
// sqrt(2), least squares on all matches by SVD, rank 2 enforced by zeroing the smallest singular value.
// Needs >= 8 matches. Throws InvalidArgument for unequal sizes or non-finite points, CalibrationError for
// too few matches, collinear points in either image or otherwise degenerate matches (null space > 1).
Eigen::Matrix3d FundamentalEightPoint(const Points2d& left, const Points2d& right);

// 7-point algorithm: exactly 7 matches give a 2-D null space F = a F1 + (1 - a) F2, and det F = 0 is a
// cubic in a: one to three real solutions, each rank 2. Same errors as FundamentalEightPoint.
std::vector<Eigen::Matrix3d> FundamentalSevenPoint(const Points2d& left, const Points2d& right);

// Sampson error of one match: (x'^T F x)^2 / ((F x)_1^2 + (F x)_2^2 + (F^T x')_1^2 + (F^T x')_2^2), in
// squared pixels: the first-order estimate of the squared distance (both images together) to the nearest
// match that satisfies the epipolar constraint exactly. Scale-free in F. NaN at an epipole (0/0).
double SampsonError(const Eigen::Matrix3d& F, const Eigen::Vector2d& left, const Eigen::Vector2d& right);
// sqrt of SampsonError, in pixels, for every match.
std::vector<double> SampsonDistances(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right);

// LO-RANSAC for F. Hypotheses come from the 7-point solver on random minimal samples and are scored by
// the MSAC cost sum(min(d^2, threshold^2)) over the Sampson distances d (pixels). Every new best hypothesis
// is polished by local optimization (iterated 8-point least squares on its inliers); the final model is
// refit on all inliers and refined by Levenberg-Marquardt on the Sampson distances (RefineFundamental),
// with the inlier set re-evaluated between refinements. Stops when `confidence` says an all-inlier sample
// has been drawn (adaptive count from the best inlier ratio) or after `max_iterations` samples.
struct FundamentalRansacOptions {
  double threshold_px = 1.0;   // a match is an inlier when its Sampson distance is <= this (pixels)
  double confidence = 0.999;   // in (0, 1)
  int max_iterations = 10000;  // minimal samples drawn at most
  // The random generator's seed (std::mt19937_64, indices by modulo): the same seed and input give the same
  // result on every platform. Pass a varying seed (e.g. std::random_device) for independent runs.
  std::uint64_t seed = 0;
  bool local_optimization = true;  // LO step on each new best hypothesis
  bool refine = true;              // final Levenberg-Marquardt on the inliers' Sampson distances
};

struct FundamentalEstimate {
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();  // unit Frobenius norm, rank 2
  std::vector<std::uint8_t> inliers;            // one per match: 1 = inlier (Sampson distance <= threshold)
  int num_inliers = 0;
  int iterations = 0;           // minimal samples drawn
  double rms_sampson_px = 0.0;  // RMS Sampson distance over the inliers
};

// Needs >= 8 matches (7 for the samples, 8 for the refit) in general position and at least 8 inliers.
// Throws InvalidArgument for bad sizes, non-finite points or options out of range; CalibrationError
// for too few matches, all points collinear, or when no model with >= 8 inliers is found.
FundamentalEstimate FindFundamentalRansac(const Points2d& left, const Points2d& right,
                                          const FundamentalRansacOptions& options = {});

// Levenberg-Marquardt on the Sampson distances of the given matches (all treated as inliers), with F kept
// exactly rank 2 by the parameterization F = U diag(1, s, 0) V^T (7 degrees of freedom). Returns F with unit
// Frobenius norm and a total squared Sampson error no larger than that of the start (made rank 2 first if it
// is not). Needs >= 8 matches, the points of neither image collinear.
Eigen::Matrix3d RefineFundamental(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right,
                                  int max_iterations = 30);

// Epipolar lines like cv::computeCorrespondEpilines: for points in image `image_of_points` (1 = left,
// 2 = right) the lines (a, b, c) in the OTHER image, l' = F x (image 1) or l = F^T x' (image 2), scaled so
// that a^2 + b^2 = 1 (sign kept): a x + b y + c is then the signed distance in pixels. A point at the epipole
// has no line: NaN. Throws InvalidArgument for image_of_points not 1 or 2 or a non-finite F.
std::vector<Eigen::Vector3d> EpipolarLines(const Eigen::Matrix3d& F, const Points2d& points, int image_of_points);

// ---- Essential matrix and relative pose ----------------------------------------------------------------

// E = K_right^T F K_left, projected onto the essential manifold (singular values made (1, 1, 0) by SVD).
Eigen::Matrix3d EssentialFromFundamental(const Eigen::Matrix3d& F, const Eigen::Matrix3d& K_left,
                                         const Eigen::Matrix3d& K_right);
// E = [t]x R of right_from_left, NOT rescaled (its norm is sqrt(2) |t|), as stereo calibration reports it.
Eigen::Matrix3d EssentialFromPose(const Rigid3d& right_from_left);
// F = K_right^-T E K_left^-1, NOT rescaled (so that F of EssentialFromPose keeps the metric scale chain).
Eigen::Matrix3d FundamentalFromEssential(const Eigen::Matrix3d& E, const Eigen::Matrix3d& K_left,
                                         const Eigen::Matrix3d& K_right);

// The four poses of an essential matrix, like cv::decomposeEssentialMat: E = U diag(1,1,0) V^T with
// det U, det V > 0, R1 = U W V^T, R2 = U W^T V^T (W = [0 1 0; -1 0 0; 0 0 1]), t = +-U e3 (unit).
struct EssentialDecomposition {
  Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R2 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  // (R1, t), (R2, t), (R1, -t), (R2, -t): the candidates for right_from_left.
  std::array<Rigid3d, 4> Candidates() const;
};
// Throws InvalidArgument for a non-finite E, CalibrationError when E is not of rank >= 2 (e.g. zero).
EssentialDecomposition DecomposeEssential(const Eigen::Matrix3d& E);

struct RelativePose {
  Rigid3d right_from_left;             // |t| = 1: the scale is not observable from matches
  std::vector<std::uint8_t> in_front;  // per match: used (mask) and triangulated in front of both cameras
  int num_in_front = 0;
};

// Cheirality test like cv::recoverPose: each of the four candidates triangulates the (unmasked) matches
// (linear DLT, normalized coordinates) and counts the points in front of both cameras and closer than
// `max_depth` (in units of the baseline; farther points are near infinity and their side is noise). The
// candidate with the most wins. `mask` (empty = all) selects the matches used, e.g. RANSAC inliers.
// Throws CalibrationError when no candidate puts any point in front of both cameras.
RelativePose RecoverPose(const Eigen::Matrix3d& E, const Points2d& left_normalized, const Points2d& right_normalized,
                         double max_depth = 50.0, const std::vector<std::uint8_t>& mask = {});
// The same on pixels of two pinhole cameras (normalized as K^-1 x).
RelativePose RecoverPose(const Eigen::Matrix3d& E, const Points2d& left_px, const Points2d& right_px,
                         const Eigen::Matrix3d& K_left, const Eigen::Matrix3d& K_right, double max_depth = 50.0,
                         const std::vector<std::uint8_t>& mask = {});

// Relative pose from pixel matches alone: FindFundamentalRansac on the pixels, E = EssentialFromFundamental,
// then RecoverPose on the inliers. `in_front` is the RANSAC inliers that pass the cheirality test.
// For matches already in normalized coordinates pass K = identity (threshold_px is then in those units).
// (Unlike cv::findEssentialMat + cv::recoverPose, E comes from a 7-degree-of-freedom F projected onto the
// essential manifold, not from a 5-point solver: fine for well-spread matches, less so for small motions.)
struct RelativePoseEstimate {
  RelativePose pose;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  FundamentalEstimate fundamental;
};
RelativePoseEstimate RelativePoseFromMatches(const Points2d& left_px, const Points2d& right_px,
                                             const Eigen::Matrix3d& K_left, const Eigen::Matrix3d& K_right,
                                             const FundamentalRansacOptions& options = {}, double max_depth = 50.0);

}  // namespace stereorig
