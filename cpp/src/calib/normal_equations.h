#pragma once
// Gauss-Newton normal equations J^T J of a calibration, kept in the block structure bundle problems have:
// camera parameters (A), camera-pose couplings (B_v) and one 6x6 block per view (C_v). Inverting through
// the Schur complement S = A - sum B_v C_v^-1 B_v^T costs O(V) instead of O(V^3).
#include <Eigen/Core>
#include <vector>

namespace stereorig::calib_internal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using MatrixX6d = Eigen::Matrix<double, Eigen::Dynamic, 6>;

struct NormalEquations {
  NormalEquations(int num_camera_params, int num_views);
  // Adds one residual row pair: J_cam (2 x F over the free camera params) and J_pose (2 x 6) of view v.
  void Add(int view, const Eigen::Matrix<double, 2, Eigen::Dynamic>& J_cam, const Eigen::Matrix<double, 2, 6>& J_pose);

  Eigen::MatrixXd A;
  std::vector<MatrixX6d> B;
  std::vector<Matrix6d> C;
};

struct Covariances {
  Eigen::MatrixXd camera;       // F x F
  std::vector<Matrix6d> poses;  // per view (marginal)
};

// (J^T J)^-1 blocks times sigma2. Returns false when S or a C_v is not invertible (an unobservable
// parameter).
bool InvertNormalEquations(const NormalEquations& ne, double sigma2, Covariances* out);

}  // namespace stereorig::calib_internal
