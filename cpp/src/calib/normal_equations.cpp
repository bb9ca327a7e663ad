#include "normal_equations.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace stereorig::calib_internal {

NormalEquations::NormalEquations(int num_camera_params, int num_views)
    : A(Eigen::MatrixXd::Zero(num_camera_params, num_camera_params)),
      B(static_cast<std::size_t>(num_views), MatrixX6d::Zero(num_camera_params, 6)),
      C(static_cast<std::size_t>(num_views), Matrix6d::Zero()) {}

void NormalEquations::Add(int view, const Eigen::Matrix<double, 2, Eigen::Dynamic>& J_cam,
                          const Eigen::Matrix<double, 2, 6>& J_pose) {
  const auto v = static_cast<std::size_t>(view);
  A.noalias() += J_cam.transpose() * J_cam;
  B[v].noalias() += J_cam.transpose() * J_pose;
  C[v].noalias() += J_pose.transpose() * J_pose;
}

namespace {

// Inverse of a symmetric positive semi-definite matrix after a Jacobi-style equilibration (parameters have
// very different units: fx in pixels, k3 unitless). Directions with eigenvalues below 1e-12 of the largest
// are not determined by the data (e.g. rational_polynomial's numerator/denominator trade-off): they get the
// variance of that floor, huge but finite, so their parameters report a huge standard deviation instead
// of breaking the others. Returns false only for non-finite or non-positive diagonals.
bool InvertSpd(const Eigen::MatrixXd& M, Eigen::MatrixXd* inverse) {
  const Eigen::Index n = M.rows();
  if (n == 0) {
    inverse->resize(0, 0);
    return true;
  }
  Eigen::VectorXd d = M.diagonal();
  if ((d.array() <= 0).any() || !d.allFinite()) return false;
  const Eigen::VectorXd s = d.array().rsqrt();
  const Eigen::MatrixXd E = s.asDiagonal() * M * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(E);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::VectorXd ev = eig.eigenvalues().cwiseMax(1e-12 * eig.eigenvalues()(n - 1));
  const Eigen::MatrixXd Einv = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  *inverse = s.asDiagonal() * Einv * s.asDiagonal();
  return true;
}

}  // namespace

bool InvertNormalEquations(const NormalEquations& ne, double sigma2, Covariances* out) {
  const std::size_t V = ne.C.size();
  std::vector<Matrix6d> Cinv(V);
  Eigen::MatrixXd S = ne.A;
  for (std::size_t v = 0; v < V; ++v) {
    Eigen::MatrixXd ci;
    if (!InvertSpd(ne.C[v], &ci)) return false;
    Cinv[v] = ci;
    S.noalias() -= ne.B[v] * Cinv[v] * ne.B[v].transpose();
  }
  Eigen::MatrixXd Sinv;
  S = 0.5 * (S + S.transpose());
  if (!InvertSpd(S, &Sinv)) return false;
  out->camera = sigma2 * Sinv;
  out->poses.resize(V);
  for (std::size_t v = 0; v < V; ++v) {
    const MatrixX6d BC = ne.B[v] * Cinv[v];  // F x 6
    out->poses[v] = sigma2 * (Cinv[v] + BC.transpose() * Sinv * BC);
  }
  return true;
}

}  // namespace stereorig::calib_internal
