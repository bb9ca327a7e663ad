// Hartley's uncalibrated rectification ("Theory and practice of projective rectification", 1999; Hartley &
// Zisserman 11.12), with the choices cv::stereoRectifyUncalibrated makes so results are comparable:
// rank-2 F by SVD, the rotation centre round((size - 1) / 2), H0 = H2 ([e2]x F + e2 (1 1 1)), an affine
// correction solved by least squares on the horizontal coordinate, and a mirror when the epipole is at -x.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/eigen_decompositions.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/rectify.h"

namespace stereorig {
namespace {

Eigen::Vector2d Apply(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  return q.hnormalized();
}

// Distance of p to the line l = (a, b, c), a x + b y + c = 0.
double LineDistance(const Eigen::Vector3d& l, const Eigen::Vector2d& p) {
  return std::abs(l.dot(p.homogeneous())) / l.head<2>().norm();
}

}  // namespace

UncalibratedRectification StereoRectifyUncalibrated(const double* left_points, const double* right_points,
                                                    std::size_t n, const Eigen::Matrix3d& F_in, int width, int height,
                                                    double threshold) {
  Require(width > 0 && height > 0, "image_size", "width and height must be positive");
  Require(F_in.allFinite(), "F", "must be finite");
  Require(std::isfinite(threshold), "threshold", "must be finite (<= 0: keep every match)");
  Require(n == 0 || (left_points != nullptr && right_points != nullptr), "points", "null pointer");
  for (std::size_t i = 0; i < 2 * n; ++i) {
    Require(std::isfinite(left_points[i]) && std::isfinite(right_points[i]), "points", "must be finite");
  }

  // Nearest rank-2 F; its null vectors are the epipoles: F e1 = 0 (left image), e2^T F = 0 (right image).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F_in, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sv = svd.singularValues();
  Require(sv[0] > 0 && sv[1] > 1e-12 * sv[0], "F", "must have rank 2 (a fundamental matrix)");
  sv[2] = 0;
  const Eigen::Matrix3d F = svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose();
  Eigen::Vector3d e2 = svd.matrixU().col(2);
  if (e2.z() < 0) e2 = -e2;  // OpenCV's sign: e2_z >= 0 (w = 0 keeps the SVD's sign; either is valid)

  // Matches consistent with F (both epipolar distances within the threshold).
  UncalibratedRectification out;
  out.inliers.assign(n, 0);
  std::vector<Eigen::Vector2d> m1, m2;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a(left_points[2 * i], left_points[2 * i + 1]);
    const Eigen::Vector2d b(right_points[2 * i], right_points[2 * i + 1]);
    if (threshold > 0) {
      const Eigen::Vector3d line_in_right = F * a.homogeneous();
      const Eigen::Vector3d line_in_left = F.transpose() * b.homogeneous();
      if (!(LineDistance(line_in_left, a) <= threshold && LineDistance(line_in_right, b) <= threshold)) continue;
    }
    out.inliers[i] = 1;
    m1.push_back(a);
    m2.push_back(b);
  }
  out.num_inliers = m1.size();
  if (m1.size() < 8) {
    throw CalibrationError("points: " + std::to_string(m1.size()) + " of " + std::to_string(n) +
                           " matches are consistent with F (threshold " + std::to_string(threshold) +
                           " px); at least 8 are needed");
  }

  // H2: translate the image centre to the origin, rotate the epipole onto +x, then send it to infinity.
  const double cx = std::round((width - 1) * 0.5), cy = std::round((height - 1) * 0.5);
  Eigen::Matrix3d to_centre = Eigen::Matrix3d::Identity();
  to_centre(0, 2) = -cx;
  to_centre(1, 2) = -cy;
  Eigen::Vector3d e = to_centre * e2;
  const bool mirror = e.x() < 0;
  const double d = std::max(std::hypot(e.x(), e.y()), std::numeric_limits<double>::epsilon());
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  rot << e.x() / d, e.y() / d, 0, -e.y() / d, e.x() / d, 0, 0, 0, 1;
  e = rot * e;  // (d, 0, e_z)
  Eigen::Matrix3d to_infinity = Eigen::Matrix3d::Identity();
  // An epipole already (nearly) at infinity needs no projective part.
  to_infinity(2, 0) = std::abs(e.z()) < 1e-6 * std::abs(e.x()) ? 0.0 : -e.z() / e.x();
  Eigen::Matrix3d from_centre = Eigen::Matrix3d::Identity();
  from_centre(0, 2) = cx;
  from_centre(1, 2) = cy;
  Eigen::Matrix3d H2 = from_centre * to_infinity * rot * to_centre;

  // H0: a left homography compatible with F (H2 M, M = [e2]x F + e2 (1 1 1)), so H0 m1 and H2 m2 share rows.
  Eigen::Matrix3d e2x;
  e2x << 0, -e2.z(), e2.y(), e2.z(), 0, -e2.x(), -e2.y(), e2.x(), 0;
  const Eigen::Matrix3d H0 = H2 * (e2x * F + e2 * Eigen::RowVector3d::Ones());

  // Ha = [a b c; 0 1 0; 0 0 1]: least-squares a x + b y + c = x' over the transformed matches (minimal
  // horizontal disparity).
  const Eigen::Index count = static_cast<Eigen::Index>(m1.size());
  Eigen::MatrixXd A(count, 3);
  Eigen::VectorXd rhs(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Vector2d p = Apply(H0, m1[static_cast<std::size_t>(i)]);
    const Eigen::Vector2d q = Apply(H2, m2[static_cast<std::size_t>(i)]);
    A.row(i) << p.x(), p.y(), 1.0;
    rhs[i] = q.x();
  }
  if (!A.allFinite() || !rhs.allFinite()) {
    throw CalibrationError("points: a match lies on the line the rectification sends to infinity");
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> ls(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d s = ls.singularValues();
  if (!(s[2] > 1e-9 * s[0])) {
    throw CalibrationError("points: the matches are degenerate (collinear after rectification)");
  }
  const Eigen::Vector3d abc = ls.solve(rhs);
  Eigen::Matrix3d Ha = Eigen::Matrix3d::Identity();
  Ha.row(0) = abc.transpose();
  Eigen::Matrix3d H1 = Ha * H0;

  if (mirror) {  // keep the images upright: turn both by 180 degrees about the centre
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip << -1, 0, 2 * cx, 0, -1, 2 * cy, 0, 0, 1;
    H1 = flip * H1;
    H2 = flip * H2;
  }
  Require(H1.allFinite() && H2.allFinite(), "F", "rectification failed (non-finite homographies)");
  out.H1 = H1;
  out.H2 = H2;
  return out;
}

}  // namespace stereorig
