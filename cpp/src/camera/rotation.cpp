#include "stereorig/camera/rotation.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

#include "stereorig/camera/ray.h"
#include "stereorig/core/error.h"

namespace stereorig {

Eigen::Matrix3d RodriguesToMatrix(const Eigen::Vector3d& w) {
  Require(w.allFinite(), "rvec", "must be finite");
  const double theta2 = w.squaredNorm();
  Require(std::isfinite(theta2), "rvec", "angle too large (|rvec| must be below 1e150 radians)");
  const double theta = std::sqrt(theta2);
  Eigen::Matrix3d W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  // R = I + A W + B W^2 with A = sin(t)/t, B = (1 - cos(t))/t^2; Taylor series near 0 keeps full precision.
  double A, B;
  if (theta < 1e-4) {
    A = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    B = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
  } else {
    A = std::sin(theta) / theta;
    B = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + A * W + B * W * W;
}

void RequireRotation(const Eigen::Matrix3d& R, const char* argument, double tol) {
  Require(R.allFinite(), argument, "rotation matrix must be finite");
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  Require(ortho <= tol && R.determinant() > 0, argument,
          "expected a rotation matrix (orthonormal, det +1), off by " + std::to_string(ortho));
}

Eigen::Vector3d MatrixToRodrigues(const Eigen::Matrix3d& R_in) {
  RequireRotation(R_in, "R");
  // Nearest rotation, so the formulas below see an orthonormal matrix. Skipped when R_in is orthonormal to
  // near rounding already: the SVD's own rounding (~1e-16 absolute per entry) would swamp the skew part of a
  // near-identity matrix, which carries small angles to full relative precision (1e-12 rad: 1e-4 relative).
  Eigen::Matrix3d R = R_in;
  if ((R_in.transpose() * R_in - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-12) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(R_in, Eigen::ComputeFullU | Eigen::ComputeFullV);
    R = svd.matrixU() * svd.matrixV().transpose();
  }

  const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(t) axis
  const double s = 0.5 * v.norm();
  const double c = std::max(-1.0, std::min(1.0, 0.5 * (R.trace() - 1.0)));
  const double theta = std::atan2(s, c);
  if (c > 0) {
    // theta < pi/2: the skew part is well conditioned; theta / sin(theta) by series near 0.
    const double k = s < 1e-6 ? 0.5 * (1.0 + theta * theta / 6.0) : 0.5 * theta / s;
    return k * v;
  }
  // theta >= pi/2: the axis from the symmetric part (R + R^T)/2 - c I = (1 - c) a a^T, exact up to pi;
  // the skew part only picks its sign.
  const Eigen::Matrix3d S = 0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity();
  int i;
  S.diagonal().maxCoeff(&i);
  Eigen::Vector3d a = S.col(i) / std::sqrt(S(i, i) * (1.0 - c));
  a.normalize();
  if (a.dot(v) < 0) a = -a;
  return theta * a;
}

Eigen::Matrix3d RotationX(double a) {
  Require(std::isfinite(a), "angle", "must be finite");
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}

Eigen::Matrix3d RotationY(double a) {
  Require(std::isfinite(a), "angle", "must be finite");
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}

Eigen::Matrix3d RotationZ(double a) {
  Require(std::isfinite(a), "angle", "must be finite");
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

Eigen::Matrix3d EulerToMatrix(double psi, double phi, double theta) {
  Require(std::isfinite(psi) && std::isfinite(phi) && std::isfinite(theta), "psi, phi, theta", "must be finite");
  return RotationX(psi) * RotationY(phi) * RotationZ(theta);
}

Eigen::Vector3d MatrixToEuler(const Eigen::Matrix3d& R) {
  RequireRotation(R, "R");
  // From R = Rx Ry Rz, row 0 is (cos(phi)cos(theta), -cos(phi)sin(theta), sin(phi)). atan2 keeps phi exact
  // near +-pi/2, where asin(R02) loses half the digits.
  const double cphi = std::hypot(R(0, 0), R(0, 1));
  const double phi = std::atan2(R(0, 2), cphi);
  // Gimbal lock (cos(phi) at rounding level): only psi +- theta is defined; choose theta = 0.
  const double theta = cphi < 1e-14 ? 0.0 : std::atan2(-R(0, 1), R(0, 0));
  // psi from R Rz(theta)^T = Rx(psi) Ry(phi), whose middle column is (0, cos(psi), sin(psi)): well conditioned
  // at any phi, and near the lock it absorbs theta's error, so the triple reproduces R to rounding.
  const Eigen::Vector3d m = R * Eigen::Vector3d(std::sin(theta), std::cos(theta), 0.0);
  return {std::atan2(m.z(), m.y()), phi, theta};
}

Ray PixelRay(const CameraModel& camera, const Rigid3d& cam_from_world, const Eigen::Vector2d& pixel) {
  Eigen::Vector3d ray_cam;
  if (!camera.Unproject(pixel, &ray_cam)) {
    throw InvalidArgument("pixel: the camera's distortion does not invert at (" + std::to_string(pixel.x()) + ", " +
                          std::to_string(pixel.y()) + ")");
  }
  Ray ray;
  ray.origin = cam_from_world.InverseOrigin();
  ray.direction = (cam_from_world.R.transpose() * ray_cam).normalized();
  return ray;
}

}  // namespace stereorig
