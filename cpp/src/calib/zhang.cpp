// Zhang's closed-form intrinsics, board poses and first distortion guess (see zhang.h).
#include "stereorig/calib/zhang.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "core/eigen_decompositions.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

// Zhang's v_ij: v_ij^T b = h_i^T B h_j for b = (B11, B12, B22, B13, B23, B33).
Eigen::Matrix<double, 1, 6> V(const Eigen::Matrix3d& H, int i, int j) {
  const Eigen::Vector3d hi = H.col(i), hj = H.col(j);
  Eigen::Matrix<double, 1, 6> v;
  v << hi(0) * hj(0), hi(0) * hj(1) + hi(1) * hj(0), hi(1) * hj(1), hi(2) * hj(0) + hi(0) * hj(2),
      hi(2) * hj(1) + hi(1) * hj(2), hi(2) * hj(2);
  return v;
}

// Pixel -> conditioned coordinates: centred on the image, scaled by its larger side.
Eigen::Matrix3d Conditioner(int width, int height) {
  const double s = std::max(width, height);
  Eigen::Matrix3d N;
  N << 1 / s, 0, -0.5 * (width - 1) / s, 0, 1 / s, -0.5 * (height - 1) / s, 0, 0, 1;
  return N;
}

std::vector<Eigen::Matrix3d> Conditioned(const std::vector<Eigen::Matrix3d>& hs, const Eigen::Matrix3d& N) {
  std::vector<Eigen::Matrix3d> out;
  for (const auto& H : hs) {
    const Eigen::Matrix3d Hn = N * H;
    out.push_back(Hn / Hn.norm());
  }
  return out;
}

// Zhang's full solution (skew constrained to zero by dropping B12). False when B is not positive definite
// or K is implausible; Kn is in conditioned coordinates.
bool SolveZhang(const std::vector<Eigen::Matrix3d>& hs, Eigen::Matrix3d* Kn) {
  const int n = static_cast<int>(hs.size());
  Eigen::MatrixXd Vm(2 * n, 5);
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix<double, 1, 6> v12 = V(hs[k], 0, 1);
    const Eigen::Matrix<double, 1, 6> d = V(hs[k], 0, 0) - V(hs[k], 1, 1);
    Vm.row(2 * k) << v12(0), v12(2), v12(3), v12(4), v12(5);
    Vm.row(2 * k + 1) << d(0), d(2), d(3), d(4), d(5);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Vm, Eigen::ComputeFullV);
  const Eigen::VectorXd s = svd.singularValues();
  if (!(s(3) > 1e-9 * s(0))) return false;  // a 2-D null space: the views do not constrain K
  Eigen::VectorXd b = svd.matrixV().col(4);
  Eigen::Matrix3d B;
  B << b(0), 0, b(2), 0, b(1), b(3), b(2), b(3), b(4);
  if (B(0, 0) < 0) B = -B;  // b is known up to sign
  // B = K^-T K^-1 = L L^T with L = K^-T lower triangular, up to scale.
  Eigen::LLT<Eigen::Matrix3d> llt(B);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix3d L = llt.matrixL();
  Eigen::Matrix3d K = L.transpose().inverse();
  K /= K(2, 2);
  K(0, 1) = 0;
  if (!(K(0, 0) > 0.05 && K(1, 1) > 0.05 && K(0, 0) < 50 && K(1, 1) < 50)) return false;
  if (std::abs(K(0, 2)) > 0.5 || std::abs(K(1, 2)) > 0.5) return false;  // centre outside the image
  *Kn = K;
  return true;
}

// Principal point at the centre (0 in conditioned coordinates); 1/fx^2, 1/fy^2 from the two orthogonality
// constraints of every view by linear least squares.
bool SolveFocalsOnly(const std::vector<Eigen::Matrix3d>& hs, Eigen::Matrix3d* Kn) {
  const int n = static_cast<int>(hs.size());
  Eigen::MatrixXd A(2 * n, 2);
  Eigen::VectorXd y(2 * n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d& H = hs[k];
    A.row(2 * k) << H(0, 0) * H(0, 1), H(1, 0) * H(1, 1);
    y(2 * k) = -H(2, 0) * H(2, 1);
    A.row(2 * k + 1) << H(0, 0) * H(0, 0) - H(0, 1) * H(0, 1), H(1, 0) * H(1, 0) - H(1, 1) * H(1, 1);
    y(2 * k + 1) = -(H(2, 0) * H(2, 0) - H(2, 1) * H(2, 1));
  }
  // Perspective terms (row 3 of H) carry all the focal information: without them f is not observable.
  if (!(y.norm() > 1e-6 * A.norm())) return false;
  const Eigen::Vector2d w = A.colPivHouseholderQr().solve(y);
  if (!(w(0) > 0 && w(1) > 0)) return false;
  Kn->setIdentity();
  (*Kn)(0, 0) = 1 / std::sqrt(w(0));
  (*Kn)(1, 1) = 1 / std::sqrt(w(1));
  return (*Kn)(0, 0) < 50 && (*Kn)(1, 1) < 50;
}

}  // namespace

IntrinsicsStart IntrinsicsFromHomographies(const std::vector<Eigen::Matrix3d>& homographies, int width, int height) {
  Require(width > 0 && height > 0, "image_size", "positive width and height");
  if (homographies.size() < 2) throw CalibrationError("intrinsics: needs at least 2 board views");
  const Eigen::Matrix3d N = Conditioner(width, height);
  const std::vector<Eigen::Matrix3d> hs = Conditioned(homographies, N);
  IntrinsicsStart out;
  Eigen::Matrix3d Kn;
  if (hs.size() < 3 || !SolveZhang(hs, &Kn)) {
    out.principal_point_assumed = true;
    if (!SolveFocalsOnly(hs, &Kn))
      throw CalibrationError(
          "the focal length is not observable: the boards look parallel to the image plane in every view; "
          "tilt the board by 20-45 degrees in several views");
  }
  out.K = N.inverse() * Kn;
  out.K /= out.K(2, 2);
  return out;
}

Rigid3d PoseFromHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& H) {
  const Eigen::Matrix3d M = K.inverse() * H;
  double lambda = 2.0 / (M.col(0).norm() + M.col(1).norm());
  if (M(2, 2) * lambda < 0) lambda = -lambda;  // the board origin is in front of the camera
  const Eigen::Vector3d r1 = lambda * M.col(0), r2 = lambda * M.col(1);
  Eigen::Matrix3d R;
  R << r1, r2, r1.cross(r2);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Ro = svd.matrixU() * svd.matrixV().transpose();
  if (Ro.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    Ro = U * svd.matrixV().transpose();
  }
  return Rigid3d(Ro, lambda * M.col(2));
}

std::vector<double> InitialDistortion(ModelId model, const Eigen::Matrix3d& K,
                                      const std::vector<Rigid3d>& cam_from_board,
                                      const std::vector<std::vector<Eigen::Vector3d>>& object_points,
                                      const std::vector<std::vector<Eigen::Vector2d>>& image_points, int num_radial) {
  std::vector<double> dist(static_cast<std::size_t>(NumDistortion(model)), 0.0);
  const int terms = std::min(num_radial, 2);
  if (terms <= 0 || dist.empty()) return dist;
  const bool fisheye = model == ModelId::kEquidistant;
  std::vector<Eigen::RowVector2d> rows;
  std::vector<double> rhs;
  const Eigen::Matrix3d Kinv = K.inverse();
  for (std::size_t v = 0; v < cam_from_board.size(); ++v) {
    for (std::size_t i = 0; i < object_points[v].size(); ++i) {
      const Eigen::Vector3d p = cam_from_board[v] * object_points[v][i];
      if (!(p.z() > 0)) continue;
      const Eigen::Vector2d xy = p.hnormalized();
      const Eigen::Vector2d obs = (Kinv * image_points[v][i].homogeneous()).hnormalized();
      const double r2 = xy.squaredNorm();
      if (fisheye) {
        // theta_d - theta = k1 theta^3 + k2 theta^5, with theta_d = |observed normalized point|.
        const double theta = std::atan(std::sqrt(r2));
        const double t2 = theta * theta;
        rows.emplace_back(theta * t2, theta * t2 * t2);
        rhs.push_back(obs.norm() - theta);
      } else {
        // In normalized coordinates: x_d - x = x (k1 r^2 + k2 r^4), the same for y.
        rows.emplace_back(xy.x() * r2, xy.x() * r2 * r2);
        rhs.push_back(obs.x() - xy.x());
        rows.emplace_back(xy.y() * r2, xy.y() * r2 * r2);
        rhs.push_back(obs.y() - xy.y());
      }
    }
  }
  if (rows.size() < 4) return dist;
  Eigen::MatrixXd A(rows.size(), terms);
  Eigen::VectorXd y(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    A.row(static_cast<Eigen::Index>(r)) = rows[r].head(terms);
    y(static_cast<Eigen::Index>(r)) = rhs[r];
  }
  const Eigen::VectorXd k = A.colPivHouseholderQr().solve(y);
  if (!k.allFinite() || (A * k - y).squaredNorm() >= y.squaredNorm()) return dist;
  for (int t = 0; t < terms; ++t) dist[static_cast<std::size_t>(t)] = k(t);
  return dist;
}

}  // namespace stereorig
