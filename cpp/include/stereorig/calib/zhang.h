#pragma once
// Zhang's closed-form start for a planar target (Zhang, "A flexible new technique for camera calibration",
// 2000), in the lecture's steps:
//   1. one homography per view, board plane (X, Y) -> pixels, by the normalized DLT;
//   2. V b = 0 by SVD, with b the 6 entries of the symmetric B = K^-T K^-1;
//   3. K from the Cholesky factor of B;
//   4. each board pose from H = K (r1 r2 t), re-orthogonalized to the nearest rotation;
//   5. a first radial distortion guess by linear least squares.
// Everything here is Eigen only; the Ceres refinement (calibrate.h) starts from its result.
#include <Eigen/Core>
#include <vector>

#include "stereorig/camera/models.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

// Homography mapping board-plane points (X, Y) to pixels, by the DLT on Hartley-normalized points,
// scaled so that H(2, 2) = 1 when possible. Needs >= 4 points in general position; throws
// CalibrationError when they are degenerate (collinear).
Eigen::Matrix3d FitHomography(const std::vector<Eigen::Vector2d>& plane, const std::vector<Eigen::Vector2d>& pixels);

// K (zero skew) from >= 3 homographies by Zhang's V b = 0. The pixel frame is first normalized around
// the image centre for conditioning. When B is not positive definite (noise, too few tilted views),
// falls back to the principal point at the image centre and solves fx, fy alone from the orthogonality
// constraints, as OpenCV's initialization does. Throws CalibrationError when even that is not
// observable (every board parallel to the image plane).
struct IntrinsicsStart {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  bool principal_point_assumed = false;  // the fallback was used
};
IntrinsicsStart IntrinsicsFromHomographies(const std::vector<Eigen::Matrix3d>& homographies, int width, int height);

// Board pose from H = K (r1 r2 t) with the scale from |K^-1 h1| and |K^-1 h2|, the board in front of the
// camera (t_z > 0), and (r1 r2 r1xr2) projected onto the nearest rotation by SVD.
Rigid3d PoseFromHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& H);

// First guess of the radial terms by linear least squares on the undistorted (ideal) projections of the
// board corners: u_d - u = (u - cx) (k1 r^2 + k2 r^4) for the Brown-Conrady models, theta_d - theta =
// theta (k1 theta^2 + k2 theta^4) for the equidistant one. Returns NumDistortion(model) coefficients
// (k1, k2 filled, the rest zero); all zero when the fit is not better than no distortion.
std::vector<double> InitialDistortion(ModelId model, const Eigen::Matrix3d& K,
                                      const std::vector<Rigid3d>& cam_from_board,
                                      const std::vector<std::vector<Eigen::Vector3d>>& object_points,
                                      const std::vector<std::vector<Eigen::Vector2d>>& image_points, int num_radial);

}  // namespace stereorig
