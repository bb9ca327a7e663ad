// Levenberg-Marquardt refinement of F on the Sampson distances, F kept exactly rank 2.
//
// Parameterization: F_n = U diag(1, s, 0) V^T in Hartley-normalized coordinates (U, V rotations updated by
// U exp([w1]x), V exp([w2]x); 3 + 1 + 3 = 7 parameters, the 7 degrees of freedom of F), and the residuals are
// the Sampson distances in pixels of F = T2^T F_n T1. Normalized coordinates keep the Jacobian well scaled.
#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <string>

#include "stereo/geometry/geometry_internal.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

struct RankTwoModel {
  Eigen::Matrix3d U = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  double s = 1.0;

  Eigen::Matrix3d Normalized() const { return U * Eigen::Vector3d(1.0, s, 0.0).asDiagonal() * V.transpose(); }
  RankTwoModel Updated(const Eigen::Matrix<double, 7, 1>& d) const {
    RankTwoModel m = *this;
    const Eigen::Vector3d w1 = d.head<3>(), w2 = d.tail<3>();
    if (w1.norm() > 0) m.U = U * Eigen::AngleAxisd(w1.norm(), w1.normalized()).toRotationMatrix();
    if (w2.norm() > 0) m.V = V * Eigen::AngleAxisd(w2.norm(), w2.normalized()).toRotationMatrix();
    m.s = s + d(3);
    return m;
  }
};

// Sum of squared Sampson distances (matches at an epipole contribute nothing).
double Cost(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right) {
  double c = 0.0;
  for (std::size_t i = 0; i < left.size(); ++i) {
    const double e = geometry::SampsonSquared(F, left[i], right[i]);
    if (std::isfinite(e)) c += e;
  }
  return c;
}

}  // namespace

Eigen::Matrix3d RefineFundamental(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right,
                                  int max_iterations) {
  geometry::CheckFinite(F, "F");
  geometry::CheckMatches(left, right, 8, "RefineFundamental");
  Require(max_iterations >= 0, "max_iterations", ">= 0");
  Require(F.norm() > 0.0, "F", "a non-zero matrix");
  Eigen::Matrix3d T1, T2;
  if (!geometry::HartleyNormalization(left, &T1) || !geometry::HartleyNormalization(right, &T2))
    throw CalibrationError("RefineFundamental: the points of one image are collinear");

  // Start: F in normalized coordinates, its SVD with proper rotations (a sign flip of F changes nothing).
  const Eigen::Matrix3d Fn0 = T2.transpose().inverse() * F * T1.inverse();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Fn0, Eigen::ComputeFullU | Eigen::ComputeFullV);
  RankTwoModel model;
  model.U = svd.matrixU();
  model.V = svd.matrixV();
  if (model.U.determinant() < 0) model.U = -model.U;
  if (model.V.determinant() < 0) model.V = -model.V;
  model.s = svd.singularValues()(1) / svd.singularValues()(0);

  auto to_pixels = [&](const RankTwoModel& m) { return Eigen::Matrix3d(T2.transpose() * m.Normalized() * T1); };
  double cost = Cost(to_pixels(model), left, right);
  double lambda = 1e-3;
  const std::size_t n = left.size();
  for (int iteration = 0; iteration < max_iterations && cost > 0.0; ++iteration) {
    const Eigen::Matrix3d Fp = to_pixels(model);
    // dF_pixels / d(parameter k), exact at the current point.
    Eigen::Matrix3d G[7];
    const Eigen::Matrix3d S = Eigen::Vector3d(1.0, model.s, 0.0).asDiagonal();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix3d Ek = geometry::CrossMatrix(Eigen::Vector3d::Unit(k));
      G[k] = T2.transpose() * model.U * Ek * S * model.V.transpose() * T1;
      G[4 + k] = -(T2.transpose() * model.U * S * Ek * model.V.transpose() * T1);
    }
    G[3] = T2.transpose() * model.U * Eigen::Vector3d(0.0, 1.0, 0.0).asDiagonal() * model.V.transpose() * T1;

    Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d h1 = left[i].homogeneous(), h2 = right[i].homogeneous();
      const Eigen::Vector3d Fh1 = Fp * h1, Fth2 = Fp.transpose() * h2;
      const double e = h2.dot(Fh1);
      const double D = Fh1.head<2>().squaredNorm() + Fth2.head<2>().squaredNorm();
      if (!(D > 0.0) || !std::isfinite(e)) continue;
      const double r = e / std::sqrt(D);
      // dr/dF = de/dF / sqrt(D) - e dD/dF / (2 D^1.5)
      const Eigen::Vector3d a1(Fh1(0), Fh1(1), 0.0), a2(Fth2(0), Fth2(1), 0.0);
      const Eigen::Matrix3d dD = 2.0 * (a1 * h1.transpose() + h2 * a2.transpose());
      const Eigen::Matrix3d dr = h2 * h1.transpose() / std::sqrt(D) - e / (2.0 * D * std::sqrt(D)) * dD;
      Eigen::Matrix<double, 7, 1> J;
      for (int k = 0; k < 7; ++k) J(k) = dr.cwiseProduct(G[k]).sum();
      H.noalias() += J * J.transpose();
      g.noalias() += J * r;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::Matrix<double, 7, 7> A = H;
      A.diagonal() += lambda * (H.diagonal().array() + 1e-12).matrix();
      const Eigen::Matrix<double, 7, 1> step = A.ldlt().solve(-g);
      if (!step.allFinite()) break;
      const RankTwoModel trial = model.Updated(step);
      const double trial_cost = Cost(to_pixels(trial), left, right);
      if (trial_cost < cost) {
        const double decrease = cost - trial_cost;
        model = trial;
        cost = trial_cost;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        if (decrease <= 1e-14 * cost || step.norm() < 1e-14) iteration = max_iterations;  // converged
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  const Eigen::Matrix3d out = to_pixels(model);
  return out / out.norm();
}

}  // namespace stereorig
