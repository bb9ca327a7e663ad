// Essential matrix: from F and intrinsics, from a pose, back to F; its four poses and the cheirality test.
#include <Eigen/Dense>
#include <Eigen/SVD>

#include <cmath>
#include <string>

#include "stereo/geometry/geometry_internal.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

void CheckIntrinsics(const Eigen::Matrix3d& K, const char* argument) {
  geometry::CheckFinite(K, argument);
  Require(std::abs(K.determinant()) > 0.0, argument, "an invertible camera matrix");
}

Points2d Normalize(const Points2d& pixels, const Eigen::Matrix3d& K) {
  const Eigen::Matrix3d Ki = K.inverse();
  Points2d out(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) out[i] = (Ki * pixels[i].homogeneous()).hnormalized();
  return out;
}

// Counts the matches of one pose candidate in front of both cameras (and nearer than max_depth).
int CountInFront(const Rigid3d& pose, const Points2d& left, const Points2d& right,
                 const std::vector<std::uint8_t>& mask, double max_depth, std::vector<std::uint8_t>* in_front) {
  Matrix34d P1 = Matrix34d::Zero(), P2;
  P1.leftCols<3>().setIdentity();
  P2.leftCols<3>() = pose.R;
  P2.col(3) = pose.t;
  in_front->assign(left.size(), 0);
  int count = 0;
  for (std::size_t i = 0; i < left.size(); ++i) {
    if (!mask.empty() && !mask[i]) continue;
    const Eigen::Vector4d X = geometry::TriangulateOne(P1, P2, left[i], right[i]);
    const double w = X(3);
    const double z1 = X(2), z2 = pose.R.row(2).dot(X.head<3>()) + pose.t.z() * w;
    // W >= 0 from TriangulateOne, so depth > 0 means z > 0; the depth bound also rejects W = 0 (infinity).
    const bool ok = w > 0 && z1 > 0 && z2 > 0 && z1 < max_depth * w && z2 < max_depth * w;
    if (ok) {
      (*in_front)[i] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace

Eigen::Matrix3d EssentialFromFundamental(const Eigen::Matrix3d& F, const Eigen::Matrix3d& K_left,
                                         const Eigen::Matrix3d& K_right) {
  geometry::CheckFinite(F, "F");
  CheckIntrinsics(K_left, "K_left");
  CheckIntrinsics(K_right, "K_right");
  const Eigen::Matrix3d E = K_right.transpose() * F * K_left;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-12 * s(0)))
    throw CalibrationError("EssentialFromFundamental: F is not of rank 2 (its second singular value vanishes)");
  return svd.matrixU() * Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal() * svd.matrixV().transpose();
}

Eigen::Matrix3d EssentialFromPose(const Rigid3d& right_from_left) {
  geometry::CheckFinite(right_from_left.R, "right_from_left.R");
  geometry::CheckFinite(right_from_left.t, "right_from_left.t");
  return geometry::CrossMatrix(right_from_left.t) * right_from_left.R;
}

Eigen::Matrix3d FundamentalFromEssential(const Eigen::Matrix3d& E, const Eigen::Matrix3d& K_left,
                                         const Eigen::Matrix3d& K_right) {
  geometry::CheckFinite(E, "E");
  CheckIntrinsics(K_left, "K_left");
  CheckIntrinsics(K_right, "K_right");
  return K_right.transpose().inverse() * E * K_left.inverse();
}

std::array<Rigid3d, 4> EssentialDecomposition::Candidates() const {
  return {Rigid3d(R1, t), Rigid3d(R2, t), Rigid3d(R1, -t), Rigid3d(R2, -t)};
}

EssentialDecomposition DecomposeEssential(const Eigen::Matrix3d& E) {
  geometry::CheckFinite(E, "E");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-12 * s(0)))
    throw CalibrationError("DecomposeEssential: E must have rank 2 (two non-zero singular values)");
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  // Proper rotations: flipping the sign of U or V only flips the sign of E, which changes no pose.
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EssentialDecomposition d;
  d.R1 = U * W * V.transpose();
  d.R2 = U * W.transpose() * V.transpose();
  d.t = U.col(2);
  return d;
}

RelativePose RecoverPose(const Eigen::Matrix3d& E, const Points2d& left_normalized, const Points2d& right_normalized,
                         double max_depth, const std::vector<std::uint8_t>& mask) {
  geometry::CheckMatches(left_normalized, right_normalized, 1, "RecoverPose");
  Require(max_depth > 0, "max_depth", "a positive distance in baselines");
  Require(mask.empty() || mask.size() == left_normalized.size(), "mask",
          "empty or one entry per match (" + std::to_string(left_normalized.size()) + ")");
  const EssentialDecomposition d = DecomposeEssential(E);
  RelativePose best;
  best.num_in_front = -1;
  for (const Rigid3d& candidate : d.Candidates()) {
    std::vector<std::uint8_t> in_front;
    const int count = CountInFront(candidate, left_normalized, right_normalized, mask, max_depth, &in_front);
    if (count > best.num_in_front) {
      best.right_from_left = candidate;
      best.in_front.swap(in_front);
      best.num_in_front = count;
    }
  }
  if (best.num_in_front <= 0)
    throw CalibrationError(
        "RecoverPose: no pose candidate puts any match in front of both cameras (wrong E, "
        "swapped images, or points at infinity)");
  return best;
}

RelativePose RecoverPose(const Eigen::Matrix3d& E, const Points2d& left_px, const Points2d& right_px,
                         const Eigen::Matrix3d& K_left, const Eigen::Matrix3d& K_right, double max_depth,
                         const std::vector<std::uint8_t>& mask) {
  CheckIntrinsics(K_left, "K_left");
  CheckIntrinsics(K_right, "K_right");
  geometry::CheckMatches(left_px, right_px, 1, "RecoverPose");
  return RecoverPose(E, Normalize(left_px, K_left), Normalize(right_px, K_right), max_depth, mask);
}

RelativePoseEstimate RelativePoseFromMatches(const Points2d& left_px, const Points2d& right_px,
                                             const Eigen::Matrix3d& K_left, const Eigen::Matrix3d& K_right,
                                             const FundamentalRansacOptions& options, double max_depth) {
  CheckIntrinsics(K_left, "K_left");
  CheckIntrinsics(K_right, "K_right");
  RelativePoseEstimate out;
  out.fundamental = FindFundamentalRansac(left_px, right_px, options);
  out.E = EssentialFromFundamental(out.fundamental.F, K_left, K_right);
  out.pose = RecoverPose(out.E, left_px, right_px, K_left, K_right, max_depth, out.fundamental.inliers);
  return out;
}

}  // namespace stereorig
