// Rotations against cv::Rodrigues and exact math (near 0, near pi, Euler convention, gimbal lock), and the
// Rigid3d frame-naming identities.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "stereorig/camera/rigid3.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

const double kPi = std::acos(-1.0);

cv::Mat ToCv(const Eigen::Matrix3d& M) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = M(r, c);
  return out;
}

Eigen::Matrix3d CvRodrigues(const Eigen::Vector3d& w) {
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(w.x(), w.y(), w.z()), R);
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = R.at<double>(r, c);
  return out;
}

Eigen::Vector3d CvRodrigues(const Eigen::Matrix3d& R) {
  cv::Vec3d w;
  cv::Rodrigues(ToCv(R), w);
  return {w[0], w[1], w[2]};
}

double OrthoError(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

Eigen::Vector3d RandomAxis(std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  Eigen::Vector3d a(N(rng), N(rng), N(rng));
  return a.normalized();
}

// ---- Rodrigues ------------------------------------------------------------------------------------

TEST(Rotation, RodriguesMatchesOpenCV) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(1e-2, kPi - 1e-2);
  double worst_R = 0, worst_w = 0, worst_cv_w = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d w = angle(rng) * RandomAxis(rng);
    const Eigen::Matrix3d R = RodriguesToMatrix(w);
    worst_R = std::max(worst_R, (R - CvRodrigues(w)).cwiseAbs().maxCoeff());
    EXPECT_LT(OrthoError(R), 4e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 4e-15);
    // Matrix -> vector, on the same (exactly orthonormal up to rounding) input.
    const Eigen::Vector3d ours = MatrixToRodrigues(R);
    worst_cv_w = std::max(worst_cv_w, (ours - CvRodrigues(R)).cwiseAbs().maxCoeff());
    worst_w = std::max(worst_w, (ours - w).cwiseAbs().maxCoeff());
  }
  std::cout << "[Rodrigues vs OpenCV] matrix " << worst_R << ", vector " << worst_cv_w << ", round trip " << worst_w
            << "\n";
  EXPECT_LT(worst_R, 1e-12);
  EXPECT_LT(worst_cv_w, 1e-12);
  EXPECT_LT(worst_w, 1e-12);
  EXPECT_EQ(RodriguesToMatrix(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  EXPECT_EQ(MatrixToRodrigues(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}

TEST(Rotation, RodriguesElementaryRotations) {
  // w = angle * e_z is RotationZ(angle), etc.
  for (double a : {0.3, -1.2, 2.5, kPi / 2}) {
    EXPECT_LT((RodriguesToMatrix(Eigen::Vector3d(a, 0, 0)) - RotationX(a)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((RodriguesToMatrix(Eigen::Vector3d(0, a, 0)) - RotationY(a)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((RodriguesToMatrix(Eigen::Vector3d(0, 0, a)) - RotationZ(a)).cwiseAbs().maxCoeff(), 1e-15);
  }
  // Agrees with Eigen's AngleAxis too.
  const Eigen::Vector3d w(0.2, -0.7, 1.9);
  const Eigen::Matrix3d ref = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  EXPECT_LT((RodriguesToMatrix(w) - ref).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Rotation, RodriguesExactNearZero) {
  std::mt19937 rng(2);
  double worst_rel = 0;
  for (double angle : {1e-12, 1e-8, 1e-5, 1e-4, 2e-4}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d w = angle * RandomAxis(rng);
      const Eigen::Matrix3d R = RodriguesToMatrix(w);
      EXPECT_LT(OrthoError(R), 1e-15) << angle;
      EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
      // First order the matrix is I + [w]x: its skew part carries w to full relative precision.
      const Eigen::Vector3d skew(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
      EXPECT_LT((0.5 * skew - w).norm() / angle, 1e-14 + angle * angle) << angle;
      EXPECT_LT((R - CvRodrigues(w)).cwiseAbs().maxCoeff(), 1e-15) << angle;
      const Eigen::Vector3d back = MatrixToRodrigues(R);
      worst_rel = std::max(worst_rel, (back - w).norm() / angle);
      EXPECT_LT((back - w).norm() / angle, 1e-14)
          << "angle " << angle << ": " << back.transpose() << " vs " << w.transpose();
    }
  }
  std::cout << "[Rodrigues near 0] worst relative round-trip error " << worst_rel << "\n";
}

TEST(Rotation, RodriguesExactNearPi) {
  std::mt19937 rng(3);
  double worst = 0;
  for (double angle : {kPi - 1e-3, kPi - 1e-7, kPi - 1e-12, kPi}) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d axis = RandomAxis(rng);
      const Eigen::Vector3d w = angle * axis;
      const Eigen::Matrix3d R = RodriguesToMatrix(w);
      EXPECT_LT(OrthoError(R), 4e-15);
      EXPECT_LT((R - CvRodrigues(w)).cwiseAbs().maxCoeff(), 1e-14);
      const Eigen::Vector3d back = MatrixToRodrigues(R);
      EXPECT_LE(back.norm(), kPi + 1e-15);
      EXPECT_NEAR(back.norm(), angle, 1e-12);
      worst = std::max(worst, angle == kPi ? std::min((back - w).norm(), (back + w).norm()) : (back - w).norm());
      if (angle == kPi) {
        // Exactly pi: w and -w are the same rotation, either is correct.
        EXPECT_LT(std::min((back - w).norm(), (back + w).norm()), 1e-9) << back.transpose() << " vs " << w.transpose();
      } else {
        EXPECT_LT((back - w).norm(), 1e-9)
            << "angle pi - " << kPi - angle << ": " << back.transpose() << " vs " << w.transpose();
      }
      // Whatever the sign, the vector reproduces the matrix.
      EXPECT_LT((RodriguesToMatrix(back) - R).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  std::cout << "[Rodrigues near pi] worst round-trip error " << worst << "\n";
  // The coordinate axes at exactly pi (diagonal matrices, the hardest case for skew-part formulas).
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d w = kPi * Eigen::Vector3d::Unit(k);
    const Eigen::Vector3d back = MatrixToRodrigues(RodriguesToMatrix(w));
    EXPECT_LT(std::min((back - w).norm(), (back + w).norm()), 1e-9) << back.transpose();
    Eigen::Matrix3d D = -Eigen::Matrix3d::Identity();
    D(k, k) = 1;
    const Eigen::Vector3d back_exact = MatrixToRodrigues(D);
    EXPECT_LT(std::min((back_exact - w).norm(), (back_exact + w).norm()), 1e-12) << back_exact.transpose();
  }
}

TEST(Rotation, MatrixToRodriguesReOrthonormalizes) {
  // A rotation off by 1e-8 (as read from a text file) is accepted and gives the nearby rotation's vector.
  const Eigen::Vector3d w(0.4, -0.1, 0.25);
  Eigen::Matrix3d R = RodriguesToMatrix(w);
  R(0, 1) += 1e-8;
  EXPECT_LT((MatrixToRodrigues(R) - w).norm(), 1e-7);
}

TEST(Rotation, MatrixToRodriguesRejectsNonRotations) {
  EXPECT_THROW(MatrixToRodrigues(1.1 * Eigen::Matrix3d::Identity()), InvalidArgument);
  EXPECT_THROW(MatrixToRodrigues(Eigen::Vector3d(1, 1, -1).asDiagonal().toDenseMatrix()), InvalidArgument);
  EXPECT_THROW(MatrixToRodrigues(-Eigen::Matrix3d::Identity()), InvalidArgument);  // det -1
  EXPECT_THROW(MatrixToRodrigues(Eigen::Matrix3d::Zero()), InvalidArgument);
  Eigen::Matrix3d M;
  M << 1, 2, 3, 4, 5, 6, 7, 8, 10;
  EXPECT_THROW(MatrixToRodrigues(M), InvalidArgument);
  Eigen::Matrix3d R = RotationZ(0.3);
  R(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MatrixToRodrigues(R), InvalidArgument);
  R = RotationZ(0.3);
  R(2, 0) = 1e-3;  // off by more than the 1e-6 tolerance
  EXPECT_THROW(MatrixToRodrigues(R), InvalidArgument);
  EXPECT_THROW(MatrixToEuler(2.0 * RotationX(0.1)), InvalidArgument);
  EXPECT_THROW(RodriguesToMatrix(Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0)), InvalidArgument);
  EXPECT_NO_THROW(RequireRotation(RotationY(1.0), "R"));
  EXPECT_THROW(RequireRotation(RotationY(1.0) * 1.01, "R_left"), InvalidArgument);
  try {
    RequireRotation(Eigen::Matrix3d::Zero(), "R_left");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("R_left"), std::string::npos) << e.what();
  }
}

// ---- Euler ---------------------------------------------------------------------------------------

TEST(Rotation, ElementaryRotationsAreRightHanded) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  // The lecture's convention: a positive angle turns counter-clockwise seen from the axis' tip.
  EXPECT_LT((RotationZ(kPi / 2) * x - y).norm(), 1e-15);
  EXPECT_LT((RotationZ(kPi / 2) * y + x).norm(), 1e-15);
  EXPECT_LT((RotationX(kPi / 2) * y - z).norm(), 1e-15);
  EXPECT_LT((RotationY(kPi / 2) * z - x).norm(), 1e-15);
  Eigen::Matrix3d Rz;
  Rz << std::cos(0.3), -std::sin(0.3), 0, std::sin(0.3), std::cos(0.3), 0, 0, 0, 1;
  EXPECT_EQ(RotationZ(0.3), Rz);
  Eigen::Matrix3d Rx;
  Rx << 1, 0, 0, 0, std::cos(0.3), -std::sin(0.3), 0, std::sin(0.3), std::cos(0.3);
  EXPECT_EQ(RotationX(0.3), Rx);
  Eigen::Matrix3d Ry;
  Ry << std::cos(0.3), 0, std::sin(0.3), 0, 1, 0, -std::sin(0.3), 0, std::cos(0.3);
  EXPECT_EQ(RotationY(0.3), Ry);
}

TEST(Rotation, EulerRoundTrip) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> full(-kPi, kPi), half(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    const double psi = full(rng), phi = half(rng), theta = full(rng);
    const Eigen::Matrix3d R = EulerToMatrix(psi, phi, theta);
    EXPECT_LT((R - RotationX(psi) * RotationY(phi) * RotationZ(theta)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT(OrthoError(R), 4e-15);
    const Eigen::Vector3d e = MatrixToEuler(R);
    worst = std::max({worst, std::abs(e[0] - psi), std::abs(e[1] - phi), std::abs(e[2] - theta)});
  }
  std::cout << "[Euler round trip] worst angle error " << worst << " rad\n";
  EXPECT_LT(worst, 1e-13);
}

TEST(Rotation, EulerGimbalLock) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> full(-kPi, kPi);
  for (double phi : {kPi / 2, -kPi / 2}) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Matrix3d R = EulerToMatrix(full(rng), phi, full(rng));
      const Eigen::Vector3d e = MatrixToEuler(R);
      EXPECT_NEAR(e[1], phi, 1e-15);
      EXPECT_EQ(e[2], 0.0) << "theta is fixed to 0 at gimbal lock";
      EXPECT_LT((EulerToMatrix(e[0], e[1], e[2]) - R).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Rotation, EulerNearGimbalLock) {
  // Just short of the lock the decomposition is still unique; whatever angles come back must reproduce R.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> full(-kPi, kPi);
  double worst = 0;
  for (double d : {1e-4, 1e-6, 1e-7, 1e-9, 1e-12}) {
    for (double phi : {kPi / 2 - d, -kPi / 2 + d}) {
      for (int i = 0; i < 100; ++i) {
        const Eigen::Matrix3d R = EulerToMatrix(full(rng), phi, full(rng));
        const Eigen::Vector3d e = MatrixToEuler(R);
        const double err = (EulerToMatrix(e[0], e[1], e[2]) - R).cwiseAbs().maxCoeff();
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-12) << "phi = +-(pi/2 - " << d << ")";
      }
    }
  }
  std::cout << "[Euler near gimbal lock] worst reproduction error " << worst << "\n";
}

// ---- Rigid3d ----------------------------------------------------------------------------------------

Rigid3d RandomRigid(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-3, 3);
  return {RodriguesToMatrix(Eigen::Vector3d(U(rng), U(rng), U(rng)) / 2), Eigen::Vector3d(U(rng), U(rng), U(rng))};
}

TEST(Rigid3d, CompositionAndInverse) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> U(-5, 5);
  for (int i = 0; i < 200; ++i) {
    const Rigid3d b_from_a = RandomRigid(rng), c_from_b = RandomRigid(rng), d_from_c = RandomRigid(rng);
    const Eigen::Vector3d p_a(U(rng), U(rng), U(rng));
    // Names compose as they read: c_from_a = c_from_b * b_from_a.
    const Rigid3d c_from_a = c_from_b * b_from_a;
    EXPECT_LT((c_from_a * p_a - c_from_b * (b_from_a * p_a)).norm(), 1e-12);
    // Associativity.
    const Rigid3d d1 = (d_from_c * c_from_b) * b_from_a, d2 = d_from_c * (c_from_b * b_from_a);
    EXPECT_LT((d1.Matrix() - d2.Matrix()).cwiseAbs().maxCoeff(), 1e-12);
    // Inverse: a_from_b * b_from_a = identity both ways; (c_from_b b_from_a)^-1 = a_from_b b_from_c.
    const Rigid3d a_from_b = b_from_a.Inverse();
    EXPECT_LT(((a_from_b * b_from_a).Matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT(((b_from_a * a_from_b).Matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((a_from_b * (b_from_a * p_a) - p_a).norm(), 1e-13);
    EXPECT_LT((c_from_a.Inverse().Matrix() - (a_from_b * c_from_b.Inverse()).Matrix()).cwiseAbs().maxCoeff(), 1e-13);
    // Matrix(): the homogeneous 4x4 composes the same way and inverts to Inverse().
    EXPECT_LT((c_from_a.Matrix() - c_from_b.Matrix() * b_from_a.Matrix()).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((a_from_b.Matrix() - b_from_a.Matrix().inverse()).cwiseAbs().maxCoeff(), 1e-13);
    const Eigen::Vector4d ph = b_from_a.Matrix() * p_a.homogeneous();
    EXPECT_LT((ph.head<3>() - b_from_a * p_a).norm(), 1e-13);
    EXPECT_EQ(ph[3], 1.0);
  }
  const Rigid3d id;
  EXPECT_EQ(id.Matrix(), Eigen::Matrix4d::Identity());
}

TEST(Rigid3d, CamFromWorldNaming) {
  // cam_from_world maps world points into the camera frame; its InverseOrigin is the camera centre in the
  // world, which maps to the camera frame's origin.
  const Eigen::Matrix3d R = EulerToMatrix(0.1, -0.4, 1.3);
  const Eigen::Vector3d C(1.0, -2.0, 0.5);
  const Rigid3d cam_from_world(R, -R * C);
  EXPECT_LT((cam_from_world.InverseOrigin() - C).norm(), 1e-15);
  EXPECT_LT((cam_from_world * C).norm(), 1e-15);
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  EXPECT_LT((world_from_cam.t - C).norm(), 1e-15) << "world_from_cam.t is the camera centre";
  EXPECT_LT((world_from_cam * Eigen::Vector3d::Zero() - C).norm(), 1e-15);
  // The camera's optical axis (0, 0, 1) in the world is R's third row.
  EXPECT_LT((world_from_cam.R * Eigen::Vector3d::UnitZ() - R.row(2).transpose()).norm(), 1e-15);
  // A point 2 m in front of the camera.
  const Eigen::Vector3d X = C + 2.0 * R.row(2).transpose();
  EXPECT_LT((cam_from_world * X - Eigen::Vector3d(0, 0, 2)).norm(), 1e-14);
  // Stereo: right_from_world = right_from_left * left_from_world.
  const Rigid3d left_from_world = cam_from_world;
  const Rigid3d right_from_left(RotationY(0.02), Eigen::Vector3d(-0.12, 0, 0));
  const Rigid3d right_from_world = right_from_left * left_from_world;
  EXPECT_LT((right_from_world * X - right_from_left * (left_from_world * X)).norm(), 1e-14);
  // The right camera's centre is the baseline away from the left one's, in the left frame.
  const Eigen::Vector3d right_centre_in_left = right_from_left.InverseOrigin();
  EXPECT_NEAR(right_centre_in_left.norm(), 0.12, 1e-15);
  EXPECT_LT((left_from_world * right_from_world.InverseOrigin() - right_centre_in_left).norm(), 1e-14);
}

}  // namespace
}  // namespace stereorig
