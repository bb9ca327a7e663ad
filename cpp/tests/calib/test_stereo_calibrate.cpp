// StereoCalibrate against cv::stereoCalibrate on OpenCV's own corners, and against ground truth.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereorig/calib/stereo_calibrate.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

struct Pairs {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  std::vector<std::vector<Eigen::Vector3d>> object_e;
  std::vector<std::vector<Eigen::Vector2d>> left_e, right_e;
};

std::vector<Eigen::Vector2d> ToEigen(const std::vector<cv::Point2f>& p) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& q : p) out.emplace_back(q.x, q.y);
  return out;
}

const Pairs& OpenCvPairs() {
  static const Pairs pairs = [] {
    Pairs p;
    for (int i = 1; i <= 14; ++i) {
      std::vector<cv::Point2f> c[2];
      bool ok = true;
      for (int s = 0; s < 2 && ok; ++s) {
        char name[64];
        std::snprintf(name, sizeof name, "/%s%02d.jpg", s == 0 ? "left" : "right", i);
        const cv::Mat g = cv::imread(std::string(STEREORIG_OPENCV_DATA) + name, cv::IMREAD_GRAYSCALE);
        ok = !g.empty() && cv::findChessboardCorners(g, cv::Size(9, 6), c[s]);
        if (ok)
          cv::cornerSubPix(g, c[s], cv::Size(11, 11), cv::Size(-1, -1),
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
      }
      if (!ok) continue;
      std::vector<cv::Point3f> obj;
      std::vector<Eigen::Vector3d> obj_e;
      for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 9; ++k) {
          obj.emplace_back(k * 0.025f, r * 0.025f, 0.f);
          obj_e.emplace_back(static_cast<double>(obj.back().x), static_cast<double>(obj.back().y), 0.0);
        }
      p.object.push_back(obj);
      p.object_e.push_back(obj_e);
      p.left.push_back(c[0]);
      p.right.push_back(c[1]);
      p.left_e.push_back(ToEigen(c[0]));
      p.right_e.push_back(ToEigen(c[1]));
    }
    return p;
  }();
  return pairs;
}

CameraModel FromCv(const cv::Mat& K, const cv::Mat& D) {
  Eigen::Matrix3d k;
  cv::cv2eigen(K, k);
  std::vector<double> d(D.begin<double>(), D.end<double>());
  return CameraModel::FromK(ModelId::kPlumbBob, k, d, 640, 480);
}

void ExpectSameRig(const StereoCalibrationResult& ours, const cv::Mat& R, const cv::Mat& T, double rms, double cv_rms) {
  EXPECT_NEAR(ours.rms, cv_rms, 1e-4);
  (void)rms;
  Eigen::Matrix3d Rcv;
  cv::cv2eigen(R, Rcv);
  EXPECT_LT(MatrixToRodrigues(ours.right_from_left.R * Rcv.transpose()).norm(), 1e-5);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ours.right_from_left.t(k), T.at<double>(k), 1e-5);
}

TEST(StereoCalibrate, MatchesOpenCvWithFixedIntrinsics) {
  const Pairs& p = OpenCvPairs();
  ASSERT_GE(p.object.size(), 10u);
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(p.object, p.left, cv::Size(640, 480), K1, D1, rv, tv);
  cv::calibrateCamera(p.object, p.right, cv::Size(640, 480), K2, D2, rv, tv);
  const cv::TermCriteria tight(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 300, 1e-16);
  const double cv_rms = cv::stereoCalibrate(p.object, p.left, p.right, K1, D1, K2, D2, cv::Size(640, 480), R, T, E, F,
                                            cv::CALIB_FIX_INTRINSIC, tight);
  StereoCalibrateOptions o;
  o.fix_intrinsics = true;
  const StereoCalibrationResult ours =
      StereoCalibrate(p.object_e, p.left_e, p.right_e, FromCv(K1, D1), FromCv(K2, D2), o);
  EXPECT_TRUE(ours.dropped.empty());
  ExpectSameRig(ours, R, T, ours.rms, cv_rms);
  Eigen::Matrix3d Fcv;
  cv::cv2eigen(F, Fcv);
  Fcv /= Fcv(2, 2);
  EXPECT_LT((ours.F - Fcv).norm() / Fcv.norm(), 1e-4);
  EXPECT_GT(ours.baseline_std, 0);
  EXPECT_LT(ours.baseline_std, 0.01 * ours.right_from_left.t.norm());
}

TEST(StereoCalibrate, MatchesOpenCvJointly) {
  const Pairs& p = OpenCvPairs();
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(p.object, p.left, cv::Size(640, 480), K1, D1, rv, tv);
  cv::calibrateCamera(p.object, p.right, cv::Size(640, 480), K2, D2, rv, tv);
  const CameraModel left = FromCv(K1, D1), right = FromCv(K2, D2);
  const cv::TermCriteria tight(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 300, 1e-16);
  const double cv_rms = cv::stereoCalibrate(p.object, p.left, p.right, K1, D1, K2, D2, cv::Size(640, 480), R, T, E, F,
                                            cv::CALIB_USE_INTRINSIC_GUESS, tight);
  const StereoCalibrationResult ours = StereoCalibrate(p.object_e, p.left_e, p.right_e, left, right);
  ExpectSameRig(ours, R, T, ours.rms, cv_rms);
  EXPECT_NEAR(ours.left.fx(), K1.at<double>(0, 0), 0.01);
  EXPECT_NEAR(ours.right.cy(), K2.at<double>(1, 2), 0.01);
}

TEST(StereoCalibrate, RecoversSyntheticRigAndDropsFlippedPairs) {
  const CameraModel left(ModelId::kPlumbBob, 640, 480, {530.0, 531.0, 320.0, 240.0, -0.2, 0.05, 0.0, 0.0, 0.0});
  const CameraModel right(ModelId::kPlumbBob, 640, 480, {525.0, 526.0, 318.0, 243.0, -0.21, 0.06, 0.0, 0.0, 0.0});
  const Rigid3d rig(EulerToMatrix(0.01, -0.02, 0.005), Eigen::Vector3d(-0.1, 0.001, 0.002));
  std::vector<std::vector<Eigen::Vector3d>> obj;
  std::vector<std::vector<Eigen::Vector2d>> l, r;
  for (int v = 0; v < 8; ++v) {
    const Rigid3d pose(EulerToMatrix(0.3 * std::sin(v), 0.3 * std::cos(v), 0.1 * v),
                       Eigen::Vector3d(-0.05 + 0.01 * v, -0.05, 0.5 + 0.02 * v));
    std::vector<Eigen::Vector3d> X;
    std::vector<Eigen::Vector2d> a, b;
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 9; ++k) {
        X.emplace_back(k * 0.02, i * 0.02, 0);
        Eigen::Vector2d pa, pb;
        left.Project(pose * X.back(), &pa);
        right.Project(rig * (pose * X.back()), &pb);
        a.push_back(pa);
        b.push_back(pb);
      }
    obj.push_back(X);
    l.push_back(a);
    r.push_back(b);
  }
  std::reverse(r[5].begin(), r[5].end());  // the right view of pair 5 numbered from the other end
  const StereoCalibrationResult res = StereoCalibrate(obj, l, r, left, right);
  ASSERT_EQ(res.dropped.size(), 1u);
  EXPECT_EQ(res.dropped[0].pair, 5);
  EXPECT_LT(res.rms, 1e-6);
  EXPECT_LT((res.right_from_left.t - rig.t).norm(), 1e-8);
  EXPECT_LT(MatrixToRodrigues(res.right_from_left.R * rig.R.transpose()).norm(), 1e-9);
  for (double e : res.per_pair_epipolar_rms) EXPECT_LT(e, 1e-6);
}

TEST(StereoCalibrate, BadInput) {
  const Pairs& p = OpenCvPairs();
  const CameraModel cam(ModelId::kPlumbBob, 640, 480, {530.0, 530.0, 320.0, 240.0, 0, 0, 0, 0, 0});
  auto right = p.right_e;
  right.pop_back();
  EXPECT_THROW(StereoCalibrate(p.object_e, p.left_e, right, cam, cam), InvalidArgument);
  const CameraModel other(ModelId::kPlumbBob, 800, 600, {530.0, 530.0, 320.0, 240.0, 0, 0, 0, 0, 0});
  EXPECT_THROW(StereoCalibrate(p.object_e, p.left_e, p.right_e, cam, other), InvalidArgument);
  const std::vector<std::vector<Eigen::Vector3d>> two(p.object_e.begin(), p.object_e.begin() + 2);
  const std::vector<std::vector<Eigen::Vector2d>> l2(p.left_e.begin(), p.left_e.begin() + 2),
      r2(p.right_e.begin(), p.right_e.begin() + 2);
  EXPECT_THROW(StereoCalibrate(two, l2, r2, cam, cam), CalibrationError);
}

}  // namespace
}  // namespace stereorig
