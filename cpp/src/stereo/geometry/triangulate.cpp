// Two-view triangulation (linear DLT, optimal by Lindstrom's iterative correction) and the depth /
// disparity relations of a rectified rig.
#include <Eigen/Dense>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <string>

#include "stereo/geometry/geometry_internal.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/triangulate.h"

namespace stereorig {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckProjections(const Matrix34d& P_left, const Matrix34d& P_right) {
  geometry::CheckFinite(P_left, "P_left");
  geometry::CheckFinite(P_right, "P_right");
}

Eigen::Vector3d Dehomogenize(const Eigen::Vector4d& X) {
  if (!(std::abs(X(3)) > 0.0) || !X.allFinite()) return Eigen::Vector3d::Constant(kNaN);
  return X.head<3>() / X(3);
}

void CheckRig(double focal_px, double baseline) {
  Require(std::isfinite(focal_px) && focal_px > 0, "focal_px", "a positive focal length in pixels");
  Require(std::isfinite(baseline) && baseline > 0, "baseline", "a positive baseline");
}

}  // namespace

std::vector<Eigen::Vector4d> TriangulateDLTHomogeneous(const Matrix34d& P_left, const Matrix34d& P_right,
                                                       const Points2d& left, const Points2d& right) {
  CheckProjections(P_left, P_right);
  geometry::CheckMatches(left, right, 0, "TriangulateDLT");
  std::vector<Eigen::Vector4d> X(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) X[i] = geometry::TriangulateOne(P_left, P_right, left[i], right[i]);
  return X;
}

std::vector<Eigen::Vector3d> TriangulateDLT(const Matrix34d& P_left, const Matrix34d& P_right, const Points2d& left,
                                            const Points2d& right) {
  const std::vector<Eigen::Vector4d> H = TriangulateDLTHomogeneous(P_left, P_right, left, right);
  std::vector<Eigen::Vector3d> X(H.size());
  for (std::size_t i = 0; i < H.size(); ++i) X[i] = Dehomogenize(H[i]);
  return X;
}

Eigen::Matrix3d FundamentalFromProjections(const Matrix34d& P_left, const Matrix34d& P_right) {
  CheckProjections(P_left, P_right);
  Eigen::JacobiSVD<Matrix34d> svd(P_left, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  Require(s(2) > 1e-12 * s(0), "P_left", "a projection matrix of rank 3");
  const Eigen::Vector4d C_left = svd.matrixV().col(3);  // P_left C = 0: the left camera centre
  const Eigen::Vector3d e = P_right * C_left;           // its image in the right view: the right epipole
  Require(e.norm() > 1e-12 * P_right.norm() * C_left.norm(), "P_right",
          "a camera whose centre differs from P_left's (zero baseline has no epipolar geometry)");
  const Eigen::Matrix<double, 4, 3> pinv = P_left.transpose() * (P_left * P_left.transpose()).inverse();
  Eigen::Matrix3d ex;
  ex << 0, -e.z(), e.y(), e.z(), 0, -e.x(), -e.y(), e.x(), 0;
  const Eigen::Matrix3d F = ex * P_right * pinv;
  return F / F.norm();
}

void CorrectMatches(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right, Points2d* left_corrected,
                    Points2d* right_corrected) {
  geometry::CheckFinite(F, "F");
  geometry::CheckMatches(left, right, 0, "CorrectMatches");
  Require(left_corrected != nullptr && right_corrected != nullptr, "left_corrected, right_corrected",
          "non-null outputs");
  const Eigen::Matrix2d Et = F.topLeftCorner<2, 2>();
  Points2d l(left.size()), r(right.size());
  for (std::size_t i = 0; i < left.size(); ++i) {
    const Eigen::Vector3d h1 = left[i].homogeneous(), h2 = right[i].homogeneous();
    // Gradients of c = h2^T F h1 with respect to the left and right pixel at the measured points.
    const Eigen::Vector2d g1 = (F.transpose() * h2).head<2>(), g2 = (F * h1).head<2>();
    const double c = h2.dot(F * h1);
    // Corrections d1 = lambda n1, d2 = lambda n2 along the gradients n at the corrected points; for fixed
    // directions the constraint is a quadratic in lambda, solved exactly (the root nearest 0). Iterating
    // makes the corrections parallel to the gradients there: the optimality condition (Lindstrom 2010).
    Eigen::Vector2d n1 = g1, n2 = g2, d1 = Eigen::Vector2d::Zero(), d2 = Eigen::Vector2d::Zero();
    for (int iteration = 0; iteration < 10; ++iteration) {
      const double a = n2.dot(Et * n1);
      const double b = 0.5 * (g1.dot(n1) + g2.dot(n2));
      const double root = std::sqrt(std::max(0.0, b * b - a * c));
      const double denominator = b + std::copysign(root, b);
      if (!(std::abs(denominator) > 0.0)) break;  // zero gradient: at an epipole, nothing to correct
      const double lambda = c / denominator;
      const Eigen::Vector2d new_d1 = lambda * n1, new_d2 = lambda * n2;
      const double change = (new_d1 - d1).norm() + (new_d2 - d2).norm();
      d1 = new_d1;
      d2 = new_d2;
      if (change < 1e-12) break;
      n1 = g1 - Et.transpose() * d2;
      n2 = g2 - Et * d1;
    }
    l[i] = left[i] - d1;
    r[i] = right[i] - d2;
  }
  left_corrected->swap(l);
  right_corrected->swap(r);
}

std::vector<Eigen::Vector3d> TriangulateOptimal(const Matrix34d& P_left, const Matrix34d& P_right, const Points2d& left,
                                                const Points2d& right) {
  const Eigen::Matrix3d F = FundamentalFromProjections(P_left, P_right);
  geometry::CheckMatches(left, right, 0, "TriangulateOptimal");
  Points2d l, r;
  CorrectMatches(F, left, right, &l, &r);
  return TriangulateDLT(P_left, P_right, l, r);
}

double ReprojectionError(const Matrix34d& P, const Eigen::Vector3d& X, const Eigen::Vector2d& x) {
  const Eigen::Vector3d p = P * X.homogeneous();
  const double e = (p.head<2>() / p(2) - x).norm();
  return std::isfinite(e) ? e : kNaN;
}

double DisparityToDepth(double disparity, double focal_px, double baseline) {
  CheckRig(focal_px, baseline);
  if (!(disparity > 0) || !std::isfinite(disparity)) return kNaN;
  return focal_px * baseline / disparity;
}

Eigen::ArrayXXd DisparityToDepth(const Eigen::ArrayXXd& disparity, double focal_px, double baseline) {
  CheckRig(focal_px, baseline);
  const double fb = focal_px * baseline;
  return disparity.unaryExpr([fb](double d) { return d > 0 && std::isfinite(d) ? fb / d : kNaN; });
}

double DepthResolution(double depth, double focal_px, double baseline, double disparity_step) {
  CheckRig(focal_px, baseline);
  Require(std::isfinite(disparity_step) && disparity_step > 0, "disparity_step", "a positive disparity step in pixels");
  Require(std::isfinite(depth) && depth >= 0, "depth", "a finite depth >= 0");
  return depth * depth * disparity_step / (focal_px * baseline);
}

}  // namespace stereorig
