#pragma once
// Synthetic two-view scenes for the epipolar / triangulation tests: random 3-D points in front of a left
// camera, a right camera at a known right_from_left pose, ideal pinhole projections, optional pixel noise
// and outliers; plus conversions to OpenCV types for the comparisons.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <random>
#include <vector>

#include "stereorig/camera/rigid3.h"
#include "stereorig/stereo/epipolar.h"
#include "stereorig/stereo/triangulate.h"

namespace stereorig {
namespace test {

struct TwoViewScene {
  Eigen::Matrix3d K_left, K_right;
  Rigid3d right_from_left;
  std::vector<Eigen::Vector3d> points;  // left camera frame
  Points2d left, right;                 // measured pixels (noisy / outliers)
  Points2d left_true, right_true;       // exact projections (outliers: still the exact ones)
  std::vector<std::uint8_t> is_inlier;

  Matrix34d P_left() const {
    Matrix34d P;
    P << K_left, Eigen::Vector3d::Zero();
    return P;
  }
  Matrix34d P_right() const {
    Matrix34d P;
    P << K_right * right_from_left.R, K_right * right_from_left.t;
    return P;
  }
};

inline Eigen::Vector2d Project(const Eigen::Matrix3d& K, const Eigen::Vector3d& X) { return (K * X).hnormalized(); }

// `n` points seen by both 640x480 cameras; `noise_px` Gaussian noise on every coordinate of the inliers;
// a fraction `outliers` of the matches replaced by a uniformly random right pixel.
inline TwoViewScene MakeScene(unsigned seed, int n, double noise_px = 0.0, double outliers = 0.0, bool same_K = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-2.5, 2.5), uy(-1.8, 1.8), uz(4.0, 12.0), u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px > 0 ? noise_px : 1.0);
  TwoViewScene s;
  s.K_left << 800, 0, 320.5, 0, 790, 241.2, 0, 0, 1;
  s.K_right =
      same_K ? s.K_left : Eigen::Matrix3d((Eigen::Matrix3d() << 760, 0, 330.1, 0, 765, 248.7, 0, 0, 1).finished());
  s.right_from_left.R = Eigen::AngleAxisd(0.12, Eigen::Vector3d(0.2, -1.0, 0.15).normalized()).toRotationMatrix();
  s.right_from_left.t = Eigen::Vector3d(-0.9, 0.05, 0.12);
  auto inside = [](const Eigen::Vector2d& p) { return p.x() >= 0 && p.x() < 640 && p.y() >= 0 && p.y() < 480; };
  while (static_cast<int>(s.points.size()) < n) {
    const Eigen::Vector3d X(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d Xr = s.right_from_left * X;
    if (Xr.z() <= 0.5) continue;
    const Eigen::Vector2d l = Project(s.K_left, X), r = Project(s.K_right, Xr);
    if (!inside(l) || !inside(r)) continue;
    s.points.push_back(X);
    s.left_true.push_back(l);
    s.right_true.push_back(r);
  }
  s.left = s.left_true;
  s.right = s.right_true;
  s.is_inlier.assign(n, 1);
  for (int i = 0; i < n; ++i) {
    if (noise_px > 0) {
      s.left[i] += Eigen::Vector2d(noise(rng), noise(rng));
      s.right[i] += Eigen::Vector2d(noise(rng), noise(rng));
    }
    if (u01(rng) < outliers) {
      s.right[i] = Eigen::Vector2d(640 * u01(rng), 480 * u01(rng));
      s.is_inlier[i] = 0;
    }
  }
  return s;
}

inline std::vector<cv::Point2d> ToCv(const Points2d& p) {
  std::vector<cv::Point2d> out;
  for (const auto& q : p) out.emplace_back(q.x(), q.y());
  return out;
}

inline cv::Mat ToCv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int i = 0; i < out.rows; ++i)
    for (int j = 0; j < out.cols; ++j) out.at<double>(i, j) = m(i, j);
  return out;
}

inline Eigen::MatrixXd FromCv(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::MatrixXd out(d.rows, d.cols);
  for (int i = 0; i < d.rows; ++i)
    for (int j = 0; j < d.cols; ++j) out(i, j) = d.at<double>(i, j);
  return out;
}

// Distance between two matrices defined up to scale and sign (both scaled to unit norm).
inline double ProjectiveDistance(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const Eigen::Matrix3d a = A / A.norm(), b = B / B.norm();
  return std::min((a - b).norm(), (a + b).norm());
}

// Ground-truth F of the scene, F = K_r^-T [t]x R K_l^-1, unit norm.
inline Eigen::Matrix3d TrueFundamental(const TwoViewScene& s) {
  const Eigen::Vector3d& t = s.right_from_left.t;
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d F = s.K_right.transpose().inverse() * tx * s.right_from_left.R * s.K_left.inverse();
  return F / F.norm();
}

}  // namespace test
}  // namespace stereorig
