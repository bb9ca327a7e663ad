#pragma once
// Triangulation of matched points from two views, and the depth / disparity relations of a rectified rig.
// Projection matrices (Matrix34d) are 3x4, P = K [R | t] of cam_from_world; points are ideal (undistorted) pixels, or
// normalized coordinates when K = I. Convention as epipolar.h: x_right^T F x_left = 0.
#include <Eigen/Core>

#include <vector>

#include "stereorig/camera/camera_model.h"  // Matrix34d
#include "stereorig/stereo/epipolar.h"

namespace stereorig {

// Linear (DLT) triangulation like cv::triangulatePoints: per match, the null vector (SVD) of the 4x4 system
// x (p3^T X) - p1^T X = 0, y (p3^T X) - p2^T X = 0 of both views, dehomogenized. A point at infinity (W = 0)
// becomes NaN. Throws InvalidArgument for unequal sizes or non-finite inputs.
std::vector<Eigen::Vector3d> TriangulateDLT(const Matrix34d& P_left, const Matrix34d& P_right, const Points2d& left,
                                            const Points2d& right);
// Homogeneous result (unit norm, W >= 0 when finite), like cv::triangulatePoints' 4xN output up to scale.
std::vector<Eigen::Vector4d> TriangulateDLTHomogeneous(const Matrix34d& P_left, const Matrix34d& P_right,
                                                       const Points2d& left, const Points2d& right);

// Optimal correction of matches (like cv::correctMatches, by Lindstrom's iterative method, "Triangulation
// made easy", CVPR 2010): the nearest pair (least sum of squared pixel displacements in both images) that
// satisfies x_right^T F x_left = 0 exactly. Iterates until the update is below 1e-12 px (at most 10 steps).
void CorrectMatches(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right, Points2d* left_corrected,
                    Points2d* right_corrected);

// Optimal two-view triangulation: CorrectMatches with the F of (P_left, P_right), then the exact
// intersection of the corrected rays (DLT). Minimizes the sum of squared reprojection errors in both images,
// so it is never worse than TriangulateDLT on that measure. Needs finite cameras (left 3x3 block invertible).
std::vector<Eigen::Vector3d> TriangulateOptimal(const Matrix34d& P_left, const Matrix34d& P_right, const Points2d& left,
                                                const Points2d& right);

// F of two finite cameras: F = [e_right]x P_right P_left^+, e_right = P_right C_left (unit Frobenius norm).
Eigen::Matrix3d FundamentalFromProjections(const Matrix34d& P_left, const Matrix34d& P_right);

// Reprojection error |project(P, X) - x| in pixels (NaN when X or its projection is not finite).
double ReprojectionError(const Matrix34d& P, const Eigen::Vector3d& X, const Eigen::Vector2d& x);

// Depth of a rectified pair: Z = f B / d (f in pixels, B in metres, d in pixels). NaN for d <= 0 or a
// non-finite d. Throws InvalidArgument unless f > 0 and B > 0 are finite.
double DisparityToDepth(double disparity, double focal_px, double baseline);
// Element-wise on a whole disparity array (e.g. a disparity image as an Eigen array).
Eigen::ArrayXXd DisparityToDepth(const Eigen::ArrayXXd& disparity, double focal_px, double baseline);

// Depth resolution at depth Z: the depth change of one disparity step, dZ = Z^2 step / (f B) (the lecture's
// point: stereo is accurate only near the camera). Throws InvalidArgument unless f, B, step > 0, Z >= 0 finite.
double DepthResolution(double depth, double focal_px, double baseline, double disparity_step = 1.0);

}  // namespace stereorig
