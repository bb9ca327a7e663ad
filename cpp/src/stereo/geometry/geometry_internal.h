#pragma once
// Shared pieces of stereo/geometry: input checks, Hartley normalization and the unchecked solvers that the
// public functions and the RANSAC loop both use.
#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "stereorig/stereo/epipolar.h"
#include "stereorig/stereo/triangulate.h"

namespace stereorig {
namespace geometry {

// [t]x, the matrix with [t]x v = t x v.
inline Eigen::Matrix3d CrossMatrix(const Eigen::Vector3d& t) {
  Eigen::Matrix3d m;
  m << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return m;
}

// Throws InvalidArgument for unequal sizes or non-finite coordinates, CalibrationError for fewer than
// `min_matches`. `what` names the caller in the message.
void CheckMatches(const Points2d& left, const Points2d& right, std::size_t min_matches, const char* what);
void CheckFinite(const Eigen::MatrixXd& m, const char* argument);

// Similarity T moving the points to zero mean and mean distance sqrt(2) (Hartley's normalization).
// Returns false when the points are (numerically) collinear or coincident: the spread across their main
// direction is below 1e-5 of the spread along it.
bool HartleyNormalization(const Points2d& points, Eigen::Matrix3d* T);
// Applies T to each point.
Points2d Transform(const Eigen::Matrix3d& T, const Points2d& points);

// Least-squares F (rank 2, unit norm) of already normalized matches, >= 8 of them. False when the linear
// system's null space is not 1-D (degenerate configuration).
bool EightPointNormalized(const Points2d& left, const Points2d& right, Eigen::Matrix3d* F);
// Up to three rank-2 F (unit norm) from exactly 7 normalized matches; empty when degenerate.
std::vector<Eigen::Matrix3d> SevenPointNormalized(const Points2d& left, const Points2d& right);
// Nearest rank-2 matrix (smallest singular value zeroed), scaled to unit Frobenius norm.
Eigen::Matrix3d EnforceRank2(const Eigen::Matrix3d& F);

// Squared Sampson distance without checks (NaN at an epipole).
inline double SampsonSquared(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d h1(x1.x(), x1.y(), 1.0), h2(x2.x(), x2.y(), 1.0);
  const Eigen::Vector3d Fx1 = F * h1, Ftx2 = F.transpose() * h2;
  const double e = h2.dot(Fx1);
  return e * e / (Fx1.head<2>().squaredNorm() + Ftx2.head<2>().squaredNorm());
}

// Homogeneous DLT point (unit norm, last coordinate >= 0) of one match.
Eigen::Vector4d TriangulateOne(const Matrix34d& P1, const Matrix34d& P2, const Eigen::Vector2d& x1,
                               const Eigen::Vector2d& x2);

}  // namespace geometry
}  // namespace stereorig
