// Normalized DLT homography (Hartley & Zisserman, Algorithm 4.2).
#include <Eigen/SVD>
#include <cmath>

#include "stereorig/calib/zhang.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

// Similarity moving the centroid to 0 and the mean distance to sqrt(2).
Eigen::Matrix3d NormalizingTransform(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  double dist = 0;
  for (const auto& p : pts) dist += (p - mean).norm();
  dist /= static_cast<double>(pts.size());
  if (!(dist > 1e-12)) throw CalibrationError("homography: all points coincide");
  const double s = std::sqrt(2.0) / dist;
  Eigen::Matrix3d T;
  T << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return T;
}

}  // namespace

Eigen::Matrix3d FitHomography(const std::vector<Eigen::Vector2d>& plane, const std::vector<Eigen::Vector2d>& pixels) {
  Require(plane.size() == pixels.size(), "pixels", "as many points as the plane points");
  if (plane.size() < 4)
    throw CalibrationError("homography: needs at least 4 points, got " + std::to_string(plane.size()));
  const Eigen::Matrix3d Ta = NormalizingTransform(plane);
  const Eigen::Matrix3d Tb = NormalizingTransform(pixels);
  const int n = static_cast<int>(plane.size());
  Eigen::MatrixXd A(2 * n, 9);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d a = Ta * plane[i].homogeneous();
    const Eigen::Vector3d b = Tb * pixels[i].homogeneous();
    // b x (H a) = 0 gives two independent rows per correspondence.
    A.row(2 * i) << 0, 0, 0, -a.x(), -a.y(), -1, b.y() * a.x(), b.y() * a.y(), b.y();
    A.row(2 * i + 1) << a.x(), a.y(), 1, 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x();
  }
  // The null vector of A^T A (9x9) equals A's last right singular vector; the small SVD is far cheaper.
  const Eigen::Matrix<double, 9, 9> AtA = A.transpose() * A;
  Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(AtA, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  // Rank 8 is needed: a second (near) null vector means collinear or repeated points.
  if (!(s(7) > 1e-10 * s(0))) throw CalibrationError("homography: the points are degenerate (collinear)");
  const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = Tb.inverse() * Hn * Ta;
  if (std::abs(H(2, 2)) > 1e-12) H /= H(2, 2);
  return H;
}

}  // namespace stereorig
