// Triangulation against OpenCV (triangulatePoints, correctMatches, reprojectImageTo3D) and ground truth.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <limits>

#include "stereorig/core/error.h"
#include "stereorig/stereo/triangulate.h"
#include "two_view_scene.h"

namespace stereorig {
namespace {

using test::FromCv;
using test::MakeScene;
using test::ToCv;

cv::Mat ToCvPoints(const Points2d& p) {  // 2xN, as triangulatePoints prefers
  cv::Mat m(2, static_cast<int>(p.size()), CV_64F);
  for (int i = 0; i < m.cols; ++i) {
    m.at<double>(0, i) = p[i].x();
    m.at<double>(1, i) = p[i].y();
  }
  return m;
}

TEST(TriangulateDLT, MatchesOpenCVTriangulatePoints) {
  const auto s = MakeScene(1, 200, 0.8);
  const std::vector<Eigen::Vector3d> ours = TriangulateDLT(s.P_left(), s.P_right(), s.left, s.right);
  cv::Mat X4;
  cv::triangulatePoints(ToCv(Eigen::MatrixXd(s.P_left())), ToCv(Eigen::MatrixXd(s.P_right())), ToCvPoints(s.left),
                        ToCvPoints(s.right), X4);
  const Eigen::MatrixXd H = FromCv(X4);
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const Eigen::Vector3d theirs = H.col(i).head<3>() / H(3, i);
    EXPECT_LT((ours[i] - theirs).norm(), 1e-9 * (1 + theirs.norm())) << i;
  }
  const auto homogeneous = TriangulateDLTHomogeneous(s.P_left(), s.P_right(), s.left, s.right);
  EXPECT_NEAR(homogeneous[0].norm(), 1.0, 1e-12);
  EXPECT_GE(homogeneous[0](3), 0.0);
}

TEST(Triangulate, NoiseFreePointsRecovered) {
  const auto s = MakeScene(2, 300);
  const auto dlt = TriangulateDLT(s.P_left(), s.P_right(), s.left, s.right);
  const auto opt = TriangulateOptimal(s.P_left(), s.P_right(), s.left, s.right);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    EXPECT_LT((dlt[i] - s.points[i]).norm(), 1e-9) << i;
    EXPECT_LT((opt[i] - s.points[i]).norm(), 1e-9) << i;
  }
}

TEST(TriangulateOptimal, ReprojectionErrorNoWorseThanDLT) {
  const auto s = MakeScene(3, 300, 1.0);
  const auto dlt = TriangulateDLT(s.P_left(), s.P_right(), s.left, s.right);
  const auto opt = TriangulateOptimal(s.P_left(), s.P_right(), s.left, s.right);
  double sum_dlt = 0, sum_opt = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double e_dlt = std::pow(ReprojectionError(s.P_left(), dlt[i], s.left[i]), 2) +
                         std::pow(ReprojectionError(s.P_right(), dlt[i], s.right[i]), 2);
    const double e_opt = std::pow(ReprojectionError(s.P_left(), opt[i], s.left[i]), 2) +
                         std::pow(ReprojectionError(s.P_right(), opt[i], s.right[i]), 2);
    EXPECT_LE(e_opt, e_dlt + 1e-12) << i;
    sum_dlt += e_dlt;
    sum_opt += e_opt;
  }
  EXPECT_LT(sum_opt, sum_dlt);
}

TEST(CorrectMatches, MatchesOpenCVCorrectMatches) {
  const auto s = MakeScene(4, 200, 1.5);
  const Eigen::Matrix3d F = FundamentalFromProjections(s.P_left(), s.P_right());
  EXPECT_LT(test::ProjectiveDistance(F, test::TrueFundamental(s)), 1e-12);
  Points2d l, r;
  CorrectMatches(F, s.left, s.right, &l, &r);
  cv::Mat cl, cr;
  cv::Mat in1(1, static_cast<int>(s.left.size()), CV_64FC2), in2(1, static_cast<int>(s.left.size()), CV_64FC2);
  for (int i = 0; i < in1.cols; ++i) {
    in1.at<cv::Vec2d>(0, i) = cv::Vec2d(s.left[i].x(), s.left[i].y());
    in2.at<cv::Vec2d>(0, i) = cv::Vec2d(s.right[i].x(), s.right[i].y());
  }
  cv::correctMatches(ToCv(Eigen::MatrixXd(F)), in1, in2, cl, cr);
  for (int i = 0; i < in1.cols; ++i) {
    const cv::Vec2d a = cl.at<cv::Vec2d>(0, i), b = cr.at<cv::Vec2d>(0, i);
    EXPECT_LT((l[i] - Eigen::Vector2d(a[0], a[1])).norm(), 1e-6) << i;
    EXPECT_LT((r[i] - Eigen::Vector2d(b[0], b[1])).norm(), 1e-6) << i;
    EXPECT_LT(std::sqrt(SampsonError(F, l[i], r[i])), 1e-9) << i;
  }
}

TEST(Triangulate, ErrorsAreClear) {
  const auto s = MakeScene(5, 10);
  EXPECT_THROW(TriangulateDLT(s.P_left(), s.P_right(), s.left, Points2d(3)), InvalidArgument);
  Matrix34d bad = s.P_left();
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(TriangulateDLT(bad, s.P_right(), s.left, s.right), InvalidArgument);
  EXPECT_THROW(TriangulateOptimal(Matrix34d::Zero(), s.P_right(), s.left, s.right), InvalidArgument);
  EXPECT_THROW(TriangulateOptimal(s.P_left(), s.P_left(), s.left, s.right), InvalidArgument);  // zero baseline
  Points2d with_nan = s.left;
  with_nan[2].y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(TriangulateOptimal(s.P_left(), s.P_right(), with_nan, s.right), InvalidArgument);
}

TEST(Depth, DisparityToDepthMatchesReprojectImageTo3D) {
  const double f = 700.0, B = 0.12;
  Eigen::Matrix4d Q;  // cv::stereoRectify's Q for a horizontal rig with equal principal points
  Q << 1, 0, 0, -320.5, 0, 1, 0, -240.2, 0, 0, 0, f, 0, 0, 1 / B, 0;
  cv::Mat d(4, 5, CV_32F);
  cv::RNG(7).fill(d, cv::RNG::UNIFORM, 0.5, 90.0);
  cv::Mat xyz;
  cv::reprojectImageTo3D(d, xyz, ToCv(Eigen::MatrixXd(Q)), false, CV_32F);
  Eigen::ArrayXXd disparity(d.rows, d.cols);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) disparity(y, x) = d.at<float>(y, x);
  const Eigen::ArrayXXd Z = DisparityToDepth(disparity, f, B);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const double z = xyz.at<cv::Vec3f>(y, x)[2];
      EXPECT_NEAR(DisparityToDepth(disparity(y, x), f, B), z, 1e-5 * z);
      EXPECT_EQ(Z(y, x), DisparityToDepth(disparity(y, x), f, B));
    }
  EXPECT_TRUE(std::isnan(DisparityToDepth(0.0, f, B)));
  EXPECT_TRUE(std::isnan(DisparityToDepth(-3.0, f, B)));
  EXPECT_TRUE(std::isnan(DisparityToDepth(std::numeric_limits<double>::quiet_NaN(), f, B)));
  EXPECT_THROW(DisparityToDepth(1.0, 0.0, B), InvalidArgument);
  EXPECT_THROW(DisparityToDepth(1.0, f, -B), InvalidArgument);
}

TEST(Depth, ResolutionIsTheDepthChangeOfOneDisparityStep) {
  const double f = 700.0, B = 0.12;
  for (double d : {2.0, 10.0, 64.0}) {
    const double Z = DisparityToDepth(d, f, B);
    for (double step : {1.0, 1.0 / 16}) {
      // First order: |dZ/dd| step, by a central difference of Z(d).
      const double h = 1e-4;
      const double slope = (DisparityToDepth(d - h, f, B) - DisparityToDepth(d + h, f, B)) / (2 * h);
      EXPECT_NEAR(DepthResolution(Z, f, B, step), slope * step, 1e-6 * slope * step);
      // And it brackets the exact change between neighbouring disparities.
      const double exact_down = DisparityToDepth(d, f, B) - DisparityToDepth(d + step, f, B);
      const double exact_up = DisparityToDepth(d - step, f, B) - DisparityToDepth(d, f, B);
      EXPECT_GT(DepthResolution(Z, f, B, step), exact_down);
      EXPECT_LT(DepthResolution(Z, f, B, step), exact_up);
    }
  }
  EXPECT_NEAR(DepthResolution(8.4, f, B), 8.4 * 8.4 / 84.0, 1e-12);
  EXPECT_THROW(DepthResolution(1.0, f, B, 0.0), InvalidArgument);
  EXPECT_THROW(DepthResolution(-1.0, f, B), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
