// Epipolar geometry against OpenCV's own functions (findFundamentalMat, computeCorrespondEpilines,
// sampsonDistance, decomposeEssentialMat, recoverPose) and against the synthetic scenes' ground truth.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <limits>

#include "stereorig/core/error.h"
#include "stereorig/stereo/epipolar.h"
#include "two_view_scene.h"

namespace stereorig {
namespace {

using test::FromCv;
using test::MakeScene;
using test::ProjectiveDistance;
using test::ToCv;
using test::TrueFundamental;

double MaxAlgebraicResidual(const Eigen::Matrix3d& F, const Points2d& l, const Points2d& r) {
  double worst = 0.0;
  for (std::size_t i = 0; i < l.size(); ++i) worst = std::max(worst, std::sqrt(SampsonError(F, l[i], r[i])));
  return worst;
}

TEST(FundamentalEightPoint, MatchesOpenCVOnNoisyMatches) {
  const auto s = MakeScene(1, 120, 0.7);
  const Eigen::Matrix3d ours = FundamentalEightPoint(s.left, s.right);
  const Eigen::Matrix3d theirs = FromCv(cv::findFundamentalMat(ToCv(s.left), ToCv(s.right), cv::FM_8POINT));
  // OpenCV solves the same normalized system through the eigenvectors of A^T A (squared condition number),
  // we through the SVD of A: equal to ~1e-8.
  EXPECT_LT(ProjectiveDistance(ours, theirs), 1e-7);
  EXPECT_NEAR(ours.norm(), 1.0, 1e-12);
  EXPECT_NEAR(Eigen::JacobiSVD<Eigen::Matrix3d>(ours).singularValues()(2), 0.0, 1e-14);
}

TEST(FundamentalEightPoint, ExactOnNoiseFreeMatches) {
  for (int n : {8, 9, 50}) {
    const auto s = MakeScene(2 + n, n);
    const Eigen::Matrix3d F = FundamentalEightPoint(s.left, s.right);
    EXPECT_LT(ProjectiveDistance(F, TrueFundamental(s)), 1e-9) << n << " matches";
    EXPECT_LT(MaxAlgebraicResidual(F, s.left, s.right), 1e-8);
  }
}

TEST(FundamentalSevenPoint, SameSolutionsAsOpenCV) {
  int total = 0;
  for (unsigned seed = 10; seed < 30; ++seed) {
    const auto s = MakeScene(seed, 7, seed % 2 ? 0.5 : 0.0);
    const std::vector<Eigen::Matrix3d> ours = FundamentalSevenPoint(s.left, s.right);
    const Eigen::MatrixXd stacked = FromCv(cv::findFundamentalMat(ToCv(s.left), ToCv(s.right), cv::FM_7POINT));
    ASSERT_EQ(static_cast<int>(ours.size()) * 3, stacked.rows()) << "seed " << seed;
    total += static_cast<int>(ours.size());
    for (std::size_t k = 0; k < ours.size(); ++k) {
      double best = 1e9;
      Eigen::Matrix3d nearest;
      for (Eigen::Index j = 0; j < stacked.rows() / 3; ++j) {
        const double d = ProjectiveDistance(ours[k], stacked.block<3, 3>(3 * j, 0));
        if (d < best) best = d, nearest = stacked.block<3, 3>(3 * j, 0);
      }
      // OpenCV's 7-point solutions satisfy their own 7 matches only to ~1e-5 px (ours to ~1e-13): the
      // solutions agree to that precision, and ours fit the matches at least as well.
      EXPECT_LT(best, 1e-3) << "seed " << seed << " solution " << k;
      EXPECT_LT(MaxAlgebraicResidual(ours[k], s.left, s.right), 1e-9);
      EXPECT_LE(MaxAlgebraicResidual(ours[k], s.left, s.right),
                MaxAlgebraicResidual(nearest / nearest.norm(), s.left, s.right));
      EXPECT_LT(std::abs(ours[k].determinant()), 1e-14);
    }
    if (seed % 2 == 0) {  // noise-free: the true F is one of the solutions
      double best = 1e9;
      for (const auto& F : ours) best = std::min(best, ProjectiveDistance(F, TrueFundamental(s)));
      EXPECT_LT(best, 1e-8) << "seed " << seed;
    }
  }
  EXPECT_GT(total, 20);  // some samples do have three solutions
}

TEST(Sampson, MatchesOpenCVSampsonDistance) {
  const auto s = MakeScene(3, 40, 1.0);
  const Eigen::Matrix3d F = TrueFundamental(s);
  const std::vector<double> d = SampsonDistances(F, s.left, s.right);
  for (std::size_t i = 0; i < s.left.size(); ++i) {
    const cv::Mat p1 = (cv::Mat_<double>(3, 1) << s.left[i].x(), s.left[i].y(), 1.0);
    const cv::Mat p2 = (cv::Mat_<double>(3, 1) << s.right[i].x(), s.right[i].y(), 1.0);
    const double theirs = cv::sampsonDistance(p1, p2, test::ToCv(Eigen::MatrixXd(F)));
    EXPECT_NEAR(SampsonError(F, s.left[i], s.right[i]), theirs, 1e-12 * (1 + theirs));
    EXPECT_NEAR(d[i] * d[i], theirs, 1e-12 * (1 + theirs));
  }
}

TEST(EpipolarLines, MatchComputeCorrespondEpilines) {
  const auto s = MakeScene(4, 30, 0.3);
  const Eigen::Matrix3d F = TrueFundamental(s) * -3.7;  // scale and sign of F must not matter
  for (int image : {1, 2}) {
    const Points2d& pts = image == 1 ? s.left : s.right;
    const std::vector<Eigen::Vector3d> ours = EpipolarLines(F, pts, image);
    std::vector<cv::Point3d> theirs;
    cv::computeCorrespondEpilines(ToCv(pts), image, test::ToCv(Eigen::MatrixXd(F)), theirs);
    ASSERT_EQ(ours.size(), theirs.size());
    for (std::size_t i = 0; i < ours.size(); ++i) {
      EXPECT_NEAR(ours[i].head<2>().norm(), 1.0, 1e-12);
      EXPECT_NEAR(ours[i].x(), theirs[i].x, 1e-12);
      EXPECT_NEAR(ours[i].y(), theirs[i].y, 1e-12);
      EXPECT_NEAR(ours[i].z(), theirs[i].z, 1e-9);
    }
    // The true match lies on its line: a x + b y + c is a distance in pixels.
    const Points2d& other = image == 1 ? s.right_true : s.left_true;
    const std::vector<Eigen::Vector3d> exact = EpipolarLines(F, image == 1 ? s.left_true : s.right_true, image);
    for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(exact[i].dot(other[i].homogeneous()), 0.0, 1e-9);
  }
  EXPECT_THROW(EpipolarLines(F, s.left, 0), InvalidArgument);
}

// The must-show: 30% outliers, 0.5 px noise; >= 99% of the inliers recovered and the inliers'
// Sampson error no worse than cv::findFundamentalMat(FM_RANSAC) at the same threshold.
TEST(FindFundamentalRansac, RobustFBeatsOpenCVRansac) {
  const double threshold = 1.5;
  for (unsigned seed = 100; seed < 106; ++seed) {
    const auto s = MakeScene(seed, 500, 0.5, 0.3);
    FundamentalRansacOptions options;
    options.threshold_px = threshold;
    options.confidence = 0.99;
    options.seed = seed;
    const FundamentalEstimate ours = FindFundamentalRansac(s.left, s.right, options);
    std::vector<uchar> cv_mask;
    const Eigen::Matrix3d theirs =
        FromCv(cv::findFundamentalMat(ToCv(s.left), ToCv(s.right), cv::FM_RANSAC, threshold, 0.99, 10000, cv_mask));
    int true_inliers = 0, recovered = 0, outliers = 0, false_inliers = 0, both = 0;
    double ours_gt = 0, theirs_gt = 0, ours_both = 0, theirs_both = 0;
    for (std::size_t i = 0; i < s.left.size(); ++i) {
      const double a = std::sqrt(SampsonError(ours.F, s.left[i], s.right[i]));
      const double b = std::sqrt(SampsonError(theirs, s.left[i], s.right[i]));
      if (s.is_inlier[i]) {
        ++true_inliers;
        recovered += ours.inliers[i];
        ours_gt += a;
        theirs_gt += b;
      } else {
        ++outliers;
        false_inliers += ours.inliers[i];
      }
      if (ours.inliers[i] && cv_mask[i]) {
        ++both;
        ours_both += a;
        theirs_both += b;
      }
    }
    const double recall = static_cast<double>(recovered) / true_inliers;
    EXPECT_GE(recall, 0.99) << "seed " << seed;
    EXPECT_LE(false_inliers, 0.05 * outliers) << "seed " << seed;
    EXPECT_LE(ours_gt / true_inliers, theirs_gt / true_inliers) << "seed " << seed << ": mean Sampson on true inliers";
    EXPECT_LE(ours_both / both, theirs_both / both) << "seed " << seed << ": mean Sampson on common inliers";
    EXPECT_LT(ProjectiveDistance(ours.F, TrueFundamental(s)), 0.05);
    int counted = 0;
    for (auto m : ours.inliers) counted += m;
    EXPECT_EQ(counted, ours.num_inliers);
    EXPECT_LE(ours.rms_sampson_px, threshold);
  }
}

TEST(FindFundamentalRansac, DeterministicForASeed) {
  const auto s = MakeScene(7, 300, 0.5, 0.4);
  FundamentalRansacOptions options;
  options.seed = 42;
  options.threshold_px = 1.5;
  const auto a = FindFundamentalRansac(s.left, s.right, options);
  const auto b = FindFundamentalRansac(s.left, s.right, options);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ((a.F - b.F).norm(), 0.0);
}

TEST(FindFundamentalRansac, RefinementLowersTheSampsonError) {
  const auto s = MakeScene(8, 200, 1.0);
  const Eigen::Matrix3d linear = FundamentalEightPoint(s.left, s.right);
  const Eigen::Matrix3d refined = RefineFundamental(linear, s.left, s.right);
  double before = 0, after = 0;
  for (std::size_t i = 0; i < s.left.size(); ++i) {
    before += SampsonError(linear, s.left[i], s.right[i]);
    after += SampsonError(refined, s.left[i], s.right[i]);
  }
  EXPECT_LT(after, before);
  EXPECT_NEAR(refined.norm(), 1.0, 1e-12);
  EXPECT_LT(std::abs(refined.determinant()), 1e-14);
  // Closer to the truth than the linear estimate's total error says: it is the better estimate.
  EXPECT_LE(ProjectiveDistance(refined, TrueFundamental(s)), ProjectiveDistance(linear, TrueFundamental(s)) * 1.05);
}

TEST(Fundamental, DegenerateInputThrows) {
  const auto s = MakeScene(9, 20);
  Points2d few_l(s.left.begin(), s.left.begin() + 7), few_r(s.right.begin(), s.right.begin() + 7);
  EXPECT_THROW(FundamentalEightPoint(few_l, few_r), CalibrationError);
  EXPECT_THROW(
      FundamentalSevenPoint(Points2d(few_l.begin(), few_l.begin() + 6), Points2d(few_r.begin(), few_r.begin() + 6)),
      CalibrationError);
  EXPECT_THROW(FundamentalSevenPoint(s.left, s.right), InvalidArgument);  // 20, not 7
  EXPECT_THROW(FindFundamentalRansac(few_l, few_r), CalibrationError);
  // Unequal sizes, NaN.
  EXPECT_THROW(FundamentalEightPoint(s.left, few_r), InvalidArgument);
  Points2d with_nan = s.left;
  with_nan[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(FundamentalEightPoint(with_nan, s.right), InvalidArgument);
  EXPECT_THROW(FindFundamentalRansac(with_nan, s.right), InvalidArgument);
  EXPECT_THROW(SampsonDistances(Eigen::Matrix3d::Constant(NAN), s.left, s.right), InvalidArgument);
  // All collinear (in one image, or in both).
  Points2d line(20);
  for (int i = 0; i < 20; ++i) line[i] = Eigen::Vector2d(10.0 + 17.0 * i, 30.0 + 5.5 * i);
  EXPECT_THROW(FundamentalEightPoint(line, s.right), CalibrationError);
  EXPECT_THROW(FundamentalEightPoint(s.left, line), CalibrationError);
  EXPECT_THROW(FindFundamentalRansac(line, line), CalibrationError);
  EXPECT_THROW(FundamentalSevenPoint(Points2d(line.begin(), line.begin() + 7), few_r), CalibrationError);
  try {
    FundamentalEightPoint(line, s.right);
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
  // Coplanar scene points: F is not determined by the linear system (rank 6).
  auto plane = MakeScene(10, 30);
  for (std::size_t i = 0; i < plane.points.size(); ++i) {
    Eigen::Vector3d X = plane.points[i];
    X.z() = 6.0;
    plane.left[i] = test::Project(plane.K_left, X);
    plane.right[i] = test::Project(plane.K_right, plane.right_from_left * X);
  }
  EXPECT_THROW(FundamentalEightPoint(plane.left, plane.right), CalibrationError);
  // Options out of range.
  FundamentalRansacOptions bad;
  bad.threshold_px = 0;
  EXPECT_THROW(FindFundamentalRansac(s.left, s.right, bad), InvalidArgument);
  bad = {};
  bad.confidence = 1.0;
  EXPECT_THROW(FindFundamentalRansac(s.left, s.right, bad), InvalidArgument);
  // Pure outliers with a tight threshold: no consensus of 8.
  auto noise = MakeScene(11, 60, 0.0, 1.1);
  FundamentalRansacOptions tight;
  tight.threshold_px = 1e-6;
  tight.max_iterations = 200;
  EXPECT_THROW(FindFundamentalRansac(noise.left, noise.right, tight), CalibrationError);
}

TEST(Essential, FromFundamentalAndFromPoseAgree) {
  const auto s = MakeScene(12, 50);
  const Eigen::Matrix3d E_pose = EssentialFromPose(s.right_from_left);
  const Eigen::Matrix3d E_f = EssentialFromFundamental(TrueFundamental(s), s.K_left, s.K_right);
  EXPECT_LT(ProjectiveDistance(E_pose, E_f), 1e-12);
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(E_f).singularValues();
  EXPECT_NEAR(sv(0), 1.0, 1e-12);
  EXPECT_NEAR(sv(1), 1.0, 1e-12);
  EXPECT_NEAR(sv(2), 0.0, 1e-12);
  EXPECT_NEAR(E_pose.norm(), std::sqrt(2.0) * s.right_from_left.t.norm(), 1e-12);
  // F from E satisfies the epipolar constraint of the exact projections.
  const Eigen::Matrix3d F = FundamentalFromEssential(E_pose, s.K_left, s.K_right);
  EXPECT_LT(MaxAlgebraicResidual(F, s.left_true, s.right_true), 1e-9);
  // E_f projects a noisy F onto the manifold: still a valid essential matrix.
  const auto noisy = MakeScene(13, 100, 0.5);
  const Eigen::Matrix3d En =
      EssentialFromFundamental(FundamentalEightPoint(noisy.left, noisy.right), noisy.K_left, noisy.K_right);
  EXPECT_LT((2 * En * En.transpose() * En - (En * En.transpose()).trace() * En).norm(), 1e-12);
  EXPECT_THROW(EssentialFromFundamental(F, Eigen::Matrix3d::Zero(), s.K_right), InvalidArgument);
  EXPECT_THROW(EssentialFromFundamental(Eigen::Matrix3d::Zero(), s.K_left, s.K_right), CalibrationError);
}

TEST(Essential, DecompositionMatchesOpenCV) {
  for (unsigned seed = 20; seed < 25; ++seed) {
    const auto s = MakeScene(seed, 20, 0.5);
    const Eigen::Matrix3d E = EssentialFromFundamental(FundamentalEightPoint(s.left, s.right), s.K_left, s.K_right);
    const EssentialDecomposition d = DecomposeEssential(E);
    cv::Mat R1, R2, t;
    cv::decomposeEssentialMat(test::ToCv(Eigen::MatrixXd(E)), R1, R2, t);
    const Eigen::Matrix3d r1 = FromCv(R1), r2 = FromCv(R2);
    const Eigen::Vector3d tc = FromCv(t);
    EXPECT_LT(std::min((d.R1 - r1).norm() + (d.R2 - r2).norm(), (d.R1 - r2).norm() + (d.R2 - r1).norm()), 1e-10);
    EXPECT_LT(std::min((d.t - tc).norm(), (d.t + tc).norm()), 1e-10);
    for (const auto& c : d.Candidates()) {
      EXPECT_NEAR(c.R.determinant(), 1.0, 1e-12);
      EXPECT_LT((c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_LT(ProjectiveDistance(EssentialFromPose(c), E), 1e-10);
    }
  }
  EXPECT_THROW(DecomposeEssential(Eigen::Matrix3d::Zero()), CalibrationError);
}

Points2d Normalized(const Points2d& px, const Eigen::Matrix3d& K) {
  Points2d out;
  for (const auto& p : px) out.push_back((K.inverse() * p.homogeneous()).hnormalized());
  return out;
}

TEST(RecoverPose, MatchesOpenCVAndTheTruth) {
  for (unsigned seed = 30; seed < 34; ++seed) {
    const auto s = MakeScene(seed, 150, seed == 30 ? 0.0 : 0.5, 0.0, /*same_K=*/true);
    const Eigen::Matrix3d E = EssentialFromFundamental(FundamentalEightPoint(s.left, s.right), s.K_left, s.K_right);
    const RelativePose ours = RecoverPose(E, s.left, s.right, s.K_left, s.K_right);
    cv::Mat R, t;
    std::vector<uchar> mask(s.left.size(), 1);
    const int count = cv::recoverPose(test::ToCv(Eigen::MatrixXd(E)), ToCv(s.left), ToCv(s.right),
                                      test::ToCv(Eigen::MatrixXd(s.K_left)), R, t, mask);
    EXPECT_EQ(ours.num_in_front, count);
    EXPECT_LT((ours.right_from_left.R - FromCv(R)).norm(), 1e-9);
    EXPECT_LT((ours.right_from_left.t - Eigen::Vector3d(FromCv(t))).norm(), 1e-9);
    int disagree = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) disagree += (mask[i] != 0) != (ours.in_front[i] != 0);
    EXPECT_EQ(disagree, 0);
    // Against the truth (t only up to scale).
    const Eigen::Vector3d t_true = s.right_from_left.t.normalized();
    // Noise-free: exact; with 0.5 px noise a linear 8-point E still puts R within ~0.01 and t within ~0.05.
    EXPECT_LT((ours.right_from_left.R - s.right_from_left.R).norm(), seed == 30 ? 1e-9 : 1e-2);
    EXPECT_LT((ours.right_from_left.t - t_true).norm(), seed == 30 ? 1e-9 : 5e-2);
    // The normalized-coordinates overload is the same computation.
    const RelativePose n = RecoverPose(E, Normalized(s.left, s.K_left), Normalized(s.right, s.K_right));
    EXPECT_EQ(n.in_front, ours.in_front);
  }
}

TEST(RecoverPose, MaskAndErrors) {
  const auto s = MakeScene(35, 40, 0.0, 0.0, true);
  const Eigen::Matrix3d E = EssentialFromPose(s.right_from_left);
  std::vector<std::uint8_t> mask(s.left.size(), 1);
  for (std::size_t i = 0; i < mask.size(); i += 3) mask[i] = 0;
  const RelativePose p = RecoverPose(E, s.left, s.right, s.K_left, s.K_right, 50.0, mask);
  std::vector<uchar> cv_mask(mask.begin(), mask.end());
  cv::Mat R, t;
  const int count = cv::recoverPose(test::ToCv(Eigen::MatrixXd(E)), ToCv(s.left), ToCv(s.right),
                                    test::ToCv(Eigen::MatrixXd(s.K_left)), R, t, cv_mask);
  EXPECT_EQ(p.num_in_front, count);
  for (std::size_t i = 0; i < mask.size(); ++i) EXPECT_EQ(p.in_front[i] != 0, cv_mask[i] != 0) << i;
  EXPECT_THROW(RecoverPose(E, s.left, s.right, s.K_left, s.K_right, 50.0, std::vector<std::uint8_t>(3, 1)),
               InvalidArgument);
  EXPECT_THROW(RecoverPose(E, s.left, s.right, s.K_left, s.K_right, -1.0), InvalidArgument);
  EXPECT_THROW(RecoverPose(E, Points2d{}, Points2d{}), CalibrationError);
}

TEST(RelativePoseFromMatches, RecoversThePoseDespiteOutliers) {
  const auto s = MakeScene(40, 400, 0.5, 0.3);
  FundamentalRansacOptions options;
  options.threshold_px = 1.5;
  const RelativePoseEstimate r = RelativePoseFromMatches(s.left, s.right, s.K_left, s.K_right, options);
  const double angle = Eigen::AngleAxisd(r.pose.right_from_left.R * s.right_from_left.R.transpose()).angle();
  const double t_angle = std::acos(std::min(1.0, r.pose.right_from_left.t.dot(s.right_from_left.t.normalized())));
  EXPECT_LT(angle, 3e-3);
  EXPECT_LT(t_angle, 2e-2);
  int in_front_outliers = 0, in_front = 0;
  for (std::size_t i = 0; i < s.left.size(); ++i) {
    in_front += r.pose.in_front[i];
    in_front_outliers += r.pose.in_front[i] && !s.is_inlier[i];
    EXPECT_LE(r.pose.in_front[i], r.fundamental.inliers[i]);
  }
  EXPECT_EQ(in_front, r.pose.num_in_front);
  EXPECT_LT(in_front_outliers, 10);
}

}  // namespace
}  // namespace stereorig
