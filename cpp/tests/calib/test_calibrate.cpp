// CalibrateCamera against cv::calibrateCamera(Extended) on OpenCV's own corners, and against ground truth
// on synthetic views.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "stereorig/calib/calibrate.h"
#include "stereorig/calib/zhang.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

using Points3 = std::vector<std::vector<Eigen::Vector3d>>;
using Points2 = std::vector<std::vector<Eigen::Vector2d>>;

std::vector<Eigen::Vector3d> Board(int cols, int rows, double square) {
  std::vector<Eigen::Vector3d> pts;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) pts.emplace_back(c * square, r * square, 0);
  return pts;
}

// Views of a 9x6 board (25 mm) seen by `camera` at varied tilts, all corners inside the image.
struct Synthetic {
  Points3 object;
  Points2 image;
  std::vector<Rigid3d> poses;
};

Synthetic MakeViews(const CameraModel& camera, int n, unsigned seed, double noise_px = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-0.6, 0.6), spin(-0.3, 0.3), dist(0.35, 0.6), shift(-0.06, 0.06);
  std::normal_distribution<double> noise(0, noise_px > 0 ? noise_px : 1);
  const std::vector<Eigen::Vector3d> board = Board(9, 6, 0.025);
  const Eigen::Vector3d centre(4 * 0.025, 2.5 * 0.025, 0);
  Synthetic s;
  while (static_cast<int>(s.poses.size()) < n) {
    const Eigen::Matrix3d R = EulerToMatrix(angle(rng), angle(rng), spin(rng));
    const Eigen::Vector3d t = Eigen::Vector3d(shift(rng), shift(rng), dist(rng)) - R * centre;
    const Rigid3d pose(R, t);
    std::vector<Eigen::Vector2d> uv;
    bool inside = true;
    for (const auto& X : board) {
      Eigen::Vector2d p;
      if (!camera.Project(pose * X, &p) || p.x() < 5 || p.y() < 5 || p.x() > camera.width() - 6 ||
          p.y() > camera.height() - 6) {
        inside = false;
        break;
      }
      if (noise_px > 0) p += Eigen::Vector2d(noise(rng), noise(rng));
      uv.push_back(p);
    }
    if (!inside) continue;
    s.object.push_back(board);
    s.image.push_back(uv);
    s.poses.push_back(pose);
  }
  return s;
}

CameraModel TrueCamera() {
  return CameraModel(ModelId::kPlumbBob, 640, 480, {530.0, 528.0, 322.0, 241.0, -0.28, 0.09, 0.001, -0.0005, -0.01});
}

// OpenCV's sample pipeline corners on Debian opencv-doc's left*.jpg: findChessboardCorners + cornerSubPix (11,11).
struct OpenCvCorners {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  Points3 object_e;
  Points2 image_e;
};

const OpenCvCorners& LeftCorners() {
  static const OpenCvCorners corners = [] {
    OpenCvCorners c;
    for (int i = 1; i <= 14; ++i) {
      char name[64];
      std::snprintf(name, sizeof name, "/left%02d.jpg", i);
      const cv::Mat gray = cv::imread(std::string(STEREORIG_OPENCV_DATA) + name, cv::IMREAD_GRAYSCALE);
      if (gray.empty()) continue;
      std::vector<cv::Point2f> pts;
      if (!cv::findChessboardCorners(gray, cv::Size(9, 6), pts)) continue;
      cv::cornerSubPix(gray, pts, cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
      std::vector<cv::Point3f> obj;
      std::vector<Eigen::Vector3d> obj_e;
      std::vector<Eigen::Vector2d> img_e;
      for (int r = 0; r < 6; ++r)
        for (int col = 0; col < 9; ++col) {
          obj.emplace_back(col * 0.025f, r * 0.025f, 0.f);
          obj_e.emplace_back(static_cast<double>(obj.back().x), static_cast<double>(obj.back().y), 0.0);
        }
      for (const auto& p : pts) img_e.emplace_back(p.x, p.y);
      c.object.push_back(obj);
      c.image.push_back(pts);
      c.object_e.push_back(obj_e);
      c.image_e.push_back(img_e);
    }
    return c;
  }();
  return corners;
}

TEST(CalibrateCamera, MatchesOpenCvOnItsOwnCorners) {
  const OpenCvCorners& c = LeftCorners();
  ASSERT_EQ(c.image.size(), 13u);
  cv::Mat K, dist, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  // Tight termination so that the comparison measures the optimum, not OpenCV's 30-iteration default.
  const double cv_rms =
      cv::calibrateCamera(c.object, c.image, cv::Size(640, 480), K, dist, rvecs, tvecs, std_intr, std_extr, per_view, 0,
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  const CameraCalibrationResult ours = CalibrateCamera(c.object_e, c.image_e, 640, 480);
  EXPECT_NEAR(ours.rms, cv_rms, 1e-4);
  EXPECT_NEAR(ours.camera.fx(), K.at<double>(0, 0), 0.01);
  EXPECT_NEAR(ours.camera.fy(), K.at<double>(1, 1), 0.01);
  EXPECT_NEAR(ours.camera.cx(), K.at<double>(0, 2), 0.01);
  EXPECT_NEAR(ours.camera.cy(), K.at<double>(1, 2), 0.01);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(ours.camera.params()[4 + i], dist.at<double>(i), 2e-4) << i;
  // Standard deviations: the Gauss-Newton covariance of calibrateCameraExtended, except that OpenCV 4.6
  // divides the squared residuals by (points - parameters) where 2 coordinates per point give
  // (2 points - parameters) degrees of freedom; undo that factor and the two agree.
  double points = 0;
  for (const auto& v : c.image) points += static_cast<double>(v.size());
  const double params = 9 + 6 * static_cast<double>(c.image.size());
  const double opencv_dof_factor = std::sqrt((2 * points - params) / (points - params));
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(ours.std(i) * opencv_dof_factor, std_intr.at<double>(i), 0.02 * std_intr.at<double>(i))
        << ours.param_names[i];
  for (std::size_t v = 0; v < rvecs.size(); ++v) {
    EXPECT_NEAR(ours.per_view_rms[v], per_view.at<double>(static_cast<int>(v)), 1e-3) << v;
    const Eigen::Vector3d w = MatrixToRodrigues(ours.cam_from_board[v].R);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(w(k), rvecs[v].at<double>(k), 1e-4);
      EXPECT_NEAR(ours.cam_from_board[v].t(k), tvecs[v].at<double>(k), 1e-5);
    }
  }
}

TEST(CalibrateCamera, RecoversExactSyntheticCamera) {
  const CameraModel truth = TrueCamera();
  const Synthetic s = MakeViews(truth, 12, 7);
  const CameraCalibrationResult r = CalibrateCamera(s.object, s.image, 640, 480);
  EXPECT_LT(r.rms, 1e-6);
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(r.camera.params()[i], truth.params()[i], 1e-5 * std::max(1.0, std::abs(truth.params()[i])));
  for (std::size_t v = 0; v < s.poses.size(); ++v) EXPECT_NEAR((r.cam_from_board[v].t - s.poses[v].t).norm(), 0, 1e-8);
}

TEST(CalibrateCamera, OtherModels) {
  const CameraModel rational(ModelId::kRationalPolynomial, 640, 480,
                             {500.0, 502.0, 318.0, 243.0, 0.3, -0.05, 0.0005, 0.0002, 0.001, 0.6, -0.02, 0.01});
  const Synthetic a = MakeViews(rational, 15, 3);
  CalibrateOptions ro;
  ro.model = ModelId::kRationalPolynomial;
  const CameraCalibrationResult r = CalibrateCamera(a.object, a.image, 640, 480, ro);
  EXPECT_LT(r.rms, 1e-5);
  EXPECT_NEAR(r.camera.fx(), 500.0, 1e-3);

  const CameraModel fisheye(ModelId::kEquidistant, 640, 480, {300.0, 301.0, 320.0, 239.0, 0.05, -0.01, 0.003, -0.001});
  const Synthetic f = MakeViews(fisheye, 15, 4);
  CalibrateOptions fo;
  fo.model = ModelId::kEquidistant;
  const CameraCalibrationResult e = CalibrateCamera(f.object, f.image, 640, 480, fo);
  EXPECT_LT(e.rms, 1e-5);
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR(e.camera.params()[i], fisheye.params()[i], 1e-4 * std::max(1.0, std::abs(fisheye.params()[i])));
}

TEST(CalibrateCamera, FixedParameterOptions) {
  const Synthetic s = MakeViews(TrueCamera(), 12, 11, 0.1);
  CalibrateOptions o;
  o.fix_principal_point = true;
  o.fix_aspect_ratio = true;
  o.zero_tangent_dist = true;
  o.num_radial = 2;
  const CameraCalibrationResult r = CalibrateCamera(s.object, s.image, 640, 480, o);
  EXPECT_DOUBLE_EQ(r.camera.cx(), 319.5);
  EXPECT_DOUBLE_EQ(r.camera.cy(), 239.5);
  EXPECT_DOUBLE_EQ(r.camera.fx(), r.camera.fy());
  const std::vector<double> d = r.camera.dist();
  EXPECT_EQ(d[2], 0.0);
  EXPECT_EQ(d[3], 0.0);
  EXPECT_EQ(d[4], 0.0);
  EXPECT_EQ(r.std(2), 0.0);
  EXPECT_NEAR(r.std(0), r.std(1), 1e-12);
  EXPECT_GT(r.std(1), 0.0);

  // Any single parameter held at the initial guess.
  CalibrateOptions g;
  g.initial = TrueCamera();
  g.fixed = {"k3"};
  const CameraCalibrationResult h = CalibrateCamera(s.object, s.image, 640, 480, g);
  EXPECT_EQ(h.camera.dist()[4], -0.01);
  EXPECT_FALSE(h.free[8]);

  CalibrateOptions bad;
  bad.fixed = {"k9"};
  EXPECT_THROW(CalibrateCamera(s.object, s.image, 640, 480, bad), InvalidArgument);
  CalibrateOptions fish;
  fish.model = ModelId::kEquidistant;
  fish.zero_tangent_dist = true;
  EXPECT_THROW(CalibrateCamera(s.object, s.image, 640, 480, fish), InvalidArgument);
}

TEST(CalibrateCamera, RejectsInjectedOutliers) {
  Synthetic s = MakeViews(TrueCamera(), 12, 5, 0.1);
  s.image[2][10] += Eigen::Vector2d(4, -3);
  s.image[7][40] += Eigen::Vector2d(-6, 2);
  CalibrateOptions o;
  o.reject_outliers = 5;
  const CameraCalibrationResult r = CalibrateCamera(s.object, s.image, 640, 480, o);
  ASSERT_EQ(r.rejected.size(), 2u);
  std::set<std::pair<int, int>> got;
  for (const auto& c : r.rejected) got.insert({c.view, c.index});
  EXPECT_TRUE(got.count({2, 10}));
  EXPECT_TRUE(got.count({7, 40}));
  EXPECT_FALSE(r.inliers[2][10]);
  EXPECT_LT(r.rms, 0.2);
  EXPECT_NEAR(r.camera.fx(), 530.0, 1.0);

  // Huber down-weights them without rejection: closer to the truth than plain least squares.
  CalibrateOptions plain, huber;
  huber.loss = RobustLoss::kHuber;
  huber.loss_scale = 0.3;
  const double e_plain = std::abs(CalibrateCamera(s.object, s.image, 640, 480, plain).camera.fx() - 530.0);
  const double e_huber = std::abs(CalibrateCamera(s.object, s.image, 640, 480, huber).camera.fx() - 530.0);
  EXPECT_LT(e_huber, e_plain);
}

TEST(CalibrateCamera, RejectsOutliersWithFixedAspectRatio) {
  const CameraModel square(ModelId::kPlumbBob, 640, 480,
                           {530.0, 530.0, 322.0, 241.0, -0.28, 0.09, 0.001, -0.0005, -0.01});
  Synthetic s = MakeViews(square, 12, 6, 0.1);
  s.image[4][20] += Eigen::Vector2d(5, 3);
  CalibrateOptions o;
  o.fix_aspect_ratio = true;
  o.reject_outliers = 5;
  const CameraCalibrationResult r = CalibrateCamera(s.object, s.image, 640, 480, o);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].view, 4);
  EXPECT_EQ(r.rejected[0].index, 20);
  EXPECT_DOUBLE_EQ(r.camera.fx(), r.camera.fy());
}

TEST(CalibrateCamera, ProjectionUncertaintyMatchesMonteCarlo) {
  const Synthetic s = MakeViews(TrueCamera(), 10, 21, 0.2);
  const CameraCalibrationResult r = CalibrateCamera(s.object, s.image, 640, 480);
  const std::vector<double> px = {320, 240, 10, 10, 600, 400};
  const std::vector<double> sigma = ProjectionUncertainty(r, px.data(), 3);
  EXPECT_GT(sigma[1], sigma[0]);  // the corner is extrapolated, the centre is not
  // Sample parameters from the covariance and project the same rays: the spread's worst axis.
  Eigen::LLT<Eigen::MatrixXd> llt(r.covariance + 1e-18 * Eigen::MatrixXd::Identity(9, 9));
  const Eigen::MatrixXd L = llt.matrixL();
  std::mt19937 rng(1);
  std::normal_distribution<double> n01;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d ray;
    ASSERT_TRUE(r.camera.Unproject(Eigen::Vector2d(px[2 * k], px[2 * k + 1]), &ray));
    Eigen::Matrix2d acc = Eigen::Matrix2d::Zero();
    const int N = 4000;
    for (int i = 0; i < N; ++i) {
      Eigen::VectorXd z(9);
      for (int j = 0; j < 9; ++j) z(j) = n01(rng);
      const Eigen::VectorXd p = Eigen::Map<const Eigen::VectorXd>(r.camera.params().data(), 9) + L * z;
      const CameraModel c(ModelId::kPlumbBob, 640, 480, std::vector<double>(p.data(), p.data() + 9));
      Eigen::Vector2d uv0, uv;
      r.camera.Project(ray, &uv0);
      c.Project(ray, &uv);
      acc += (uv - uv0) * (uv - uv0).transpose() / N;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(acc);
    EXPECT_NEAR(sigma[static_cast<std::size_t>(k)], std::sqrt(eig.eigenvalues()(1)),
                0.1 * sigma[static_cast<std::size_t>(k)])
        << k;
  }
}

TEST(CalibrateCamera, BadInputIsExplained) {
  const Synthetic s = MakeViews(TrueCamera(), 6, 9);
  const Points3 two_obj(s.object.begin(), s.object.begin() + 2);
  const Points2 two_img(s.image.begin(), s.image.begin() + 2);
  EXPECT_THROW(CalibrateCamera(two_obj, two_img, 640, 480), CalibrationError);
  Points3 lifted = s.object;
  lifted[1][3].z() = 0.01;
  EXPECT_THROW(CalibrateCamera(lifted, s.image, 640, 480), CalibrationError);
  Points2 short_img = s.image;
  short_img[0].pop_back();
  EXPECT_THROW(CalibrateCamera(s.object, short_img, 640, 480), InvalidArgument);
  EXPECT_THROW(CalibrateCamera(s.object, s.image, 0, 480), InvalidArgument);

  // Every board parallel to the image plane: the focal length trades against distance.
  const CameraModel truth = TrueCamera();
  Points3 obj;
  Points2 img;
  for (int v = 0; v < 6; ++v) {
    const Rigid3d pose(RotationZ(0.2 * v), Eigen::Vector3d(-0.1 + 0.01 * v, -0.06, 0.4 + 0.03 * v));
    std::vector<Eigen::Vector2d> uv;
    for (const auto& X : Board(9, 6, 0.025)) {
      Eigen::Vector2d p;
      truth.Project(pose * X, &p);
      uv.push_back(p);
    }
    obj.push_back(Board(9, 6, 0.025));
    img.push_back(uv);
  }
  try {
    CalibrateCamera(obj, img, 640, 480);
    FAIL() << "fronto-parallel views were accepted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("tilt"), std::string::npos) << e.what();
  }
}

TEST(Zhang, ExactHomographiesGiveExactK) {
  const CameraModel pinhole(ModelId::kPinhole, 640, 480, {530.0, 528.0, 322.0, 241.0});
  const Synthetic s = MakeViews(pinhole, 5, 2);
  std::vector<Eigen::Matrix3d> hs;
  for (std::size_t v = 0; v < s.object.size(); ++v) {
    std::vector<Eigen::Vector2d> plane;
    for (const auto& X : s.object[v]) plane.push_back(X.head<2>());
    hs.push_back(FitHomography(plane, s.image[v]));
  }
  const IntrinsicsStart k = IntrinsicsFromHomographies(hs, 640, 480);
  EXPECT_FALSE(k.principal_point_assumed);
  EXPECT_NEAR(k.K(0, 0), 530.0, 1e-6);
  EXPECT_NEAR(k.K(1, 1), 528.0, 1e-6);
  EXPECT_NEAR(k.K(0, 2), 322.0, 1e-6);
  EXPECT_NEAR(k.K(1, 2), 241.0, 1e-6);
  const Rigid3d pose = PoseFromHomography(k.K, hs[0]);
  EXPECT_NEAR((pose.R - s.poses[0].R).norm(), 0, 1e-8);
  EXPECT_NEAR((pose.t - s.poses[0].t).norm(), 0, 1e-9);
}

}  // namespace
}  // namespace stereorig
