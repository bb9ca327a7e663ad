// Depth-camera calibration: IR stretch, color_from_depth from simulated IR + colour detections (against the truth
// and against cv::stereoCalibrate), the depth correction from simulated plane views, its application, the folder.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <vector>

#include "sanitizer_scale.h"
#include "stereorig/camera/io.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/depth_calibration.h"

namespace stereorig {
namespace {

constexpr double kPi = 3.14159265358979323846;

CameraModel IrCamera() {  // Kinect-v1-like IR camera with some distortion
  return CameraModel(ModelId::kPlumbBob, 640, 480, {580.0, 581.0, 319.2, 242.7, -0.12, 0.21, 0.0008, -0.0005, -0.1});
}
CameraModel ColorCamera() {  // a larger colour image: the rig's cameras need not share a size
  return CameraModel(ModelId::kPlumbBob, 1280, 1024,
                     {1050.0, 1049.0, 642.1, 508.3, 0.08, -0.15, -0.0004, 0.0007, 0.05});
}
Rigid3d TrueColorFromDepth() {
  return {RodriguesToMatrix(Eigen::Vector3d(0.004, -0.012, 0.003)), Eigen::Vector3d(-0.0251, 0.0008, 0.0015)};
}

std::vector<Eigen::Vector3d> Board(int cols, int rows, double square) {
  std::vector<Eigen::Vector3d> p;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) p.emplace_back(c * square, r * square, 0.0);
  return p;
}

bool ProjectAll(const CameraModel& cam, const Rigid3d& cam_from_board, const std::vector<Eigen::Vector3d>& X,
                std::vector<Eigen::Vector2d>* uv, double margin) {
  uv->clear();
  for (const auto& p : X) {
    Eigen::Vector2d q;
    if (!cam.Project(cam_from_board * p, &q)) return false;
    if (q.x() < margin || q.y() < margin || q.x() > cam.width() - 1 - margin || q.y() > cam.height() - 1 - margin)
      return false;
    uv->push_back(q);
  }
  return true;
}

// Board poses seen by both cameras: tilted 10-40 degrees about a random in-plane axis, 0.6-1.6 m away.
std::vector<Rigid3d> BoardPoses(int n, int cols, int rows, double square, std::mt19937& rng) {
  const CameraModel ir = IrCamera(), color = ColorCamera();
  const Rigid3d c_from_d = TrueColorFromDepth();
  const auto X = Board(cols, rows, square);
  const Eigen::Vector3d centre((cols - 1) * square / 2, (rows - 1) * square / 2, 0);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Rigid3d> poses;
  while (static_cast<int>(poses.size()) < n) {
    const double phi = 2 * kPi * u(rng), tilt = (10 + 30 * u(rng)) * kPi / 180, dist = 0.6 + u(rng);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(phi), std::sin(phi), 0)).matrix() *
                              Eigen::AngleAxisd((u(rng) - 0.5) * 0.4, Eigen::Vector3d::UnitZ()).matrix();
    const Eigen::Vector3d aim((u(rng) - 0.5) * 0.5 * dist, (u(rng) - 0.5) * 0.4 * dist, dist);
    const Rigid3d pose(R, aim - R * centre);
    std::vector<Eigen::Vector2d> a, b;
    if (ProjectAll(ir, pose, X, &a, 15) && ProjectAll(color, c_from_d * pose, X, &b, 15)) poses.push_back(pose);
  }
  return poses;
}

double RotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return MatrixToRodrigues(a * b.transpose()).norm() * 180 / kPi;
}

// ---- IR images ------------------------------------------------------------------------------------------------

TEST(IrTo8Bit, PercentilesMapToTheEndsAndHotPixelsAreIgnored) {
  // A dim 10-bit ramp 100..299 (200 values, 1000 pixels each), plus hot pixels at 1023.
  cv::Mat ir(400, 500, CV_16U);
  for (int y = 0; y < ir.rows; ++y)
    for (int x = 0; x < ir.cols; ++x)
      ir.at<unsigned short>(y, x) = static_cast<unsigned short>(100 + (y * ir.cols + x) / 1000);
  for (int k = 0; k < 50; ++k) ir.at<unsigned short>(k * 7, k * 9) = 1023;
  const cv::Mat out = IrTo8Bit(ir, 1.0, 99.0);
  ASSERT_EQ(out.type(), CV_8U);
  // The percentiles, independently: the smallest values with at least 1 % / 99 % of the pixels at or below them.
  std::vector<unsigned short> sorted(ir.begin<unsigned short>(), ir.end<unsigned short>());
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[static_cast<std::size_t>(std::ceil(0.01 * sorted.size())) - 1];
  const double hi = sorted[static_cast<std::size_t>(std::ceil(0.99 * sorted.size())) - 1];
  EXPECT_NEAR(lo, 102, 1);
  EXPECT_NEAR(hi, 297, 1);
  for (int y = 0; y < ir.rows; y += 13)
    for (int x = 0; x < ir.cols; x += 17) {
      const double v = ir.at<unsigned short>(y, x);
      const double expect = std::clamp((v - lo) * 255.0 / (hi - lo), 0.0, 255.0);
      EXPECT_NEAR(out.at<unsigned char>(y, x), expect, 0.51) << v;
    }
  // A min-max stretch would have put the whole ramp below 75 grey levels; this one spans the full range.
  double mn, mx;
  cv::minMaxLoc(out, &mn, &mx);
  EXPECT_EQ(mn, 0);
  EXPECT_EQ(mx, 255);
  // Float images: the same percentiles.
  cv::Mat f;
  ir.convertTo(f, CV_32F, 1.0 / 1023);
  const cv::Mat outf = IrTo8Bit(f, 1.0, 99.0);
  EXPECT_LE(cv::norm(outf, out, cv::NORM_INF), 1.0);
  EXPECT_EQ(cv::countNonZero(IrTo8Bit(cv::Mat(10, 10, CV_16U, cv::Scalar(7)))), 0);  // flat
}

TEST(IrTo8Bit, RejectsBadInput) {
  EXPECT_THROW(IrTo8Bit(cv::Mat()), InvalidArgument);
  EXPECT_THROW(IrTo8Bit(cv::Mat(4, 4, CV_16UC3)), InvalidArgument);
  EXPECT_THROW(IrTo8Bit(cv::Mat(4, 4, CV_64F)), InvalidArgument);
  EXPECT_THROW(IrTo8Bit(cv::Mat(4, 4, CV_16U), 50, 10), InvalidArgument);
  EXPECT_THROW(IrTo8Bit(cv::Mat(4, 4, CV_16U), -1, 10), InvalidArgument);
}

// ---- color_from_depth -----------------------------------------------------------------------------------------

struct Detections {
  std::vector<std::vector<Eigen::Vector3d>> object;
  std::vector<std::vector<Eigen::Vector2d>> ir, color;
  std::vector<std::pair<int, int>> pairs;
};

Detections Simulate(int n, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_px);
  const int cols = 8, rows = 6;
  const double square = 0.04;
  const auto X = Board(cols, rows, square);
  Detections d;
  for (const Rigid3d& pose : BoardPoses(n, cols, rows, square, rng)) {
    std::vector<Eigen::Vector2d> a, b;
    ProjectAll(IrCamera(), pose, X, &a, 0);
    ProjectAll(ColorCamera(), TrueColorFromDepth() * pose, X, &b, 0);
    for (auto& p : a) p += Eigen::Vector2d(noise(rng), noise(rng));
    for (auto& p : b) p += Eigen::Vector2d(noise(rng), noise(rng));
    d.pairs.emplace_back(static_cast<int>(d.object.size()), static_cast<int>(d.object.size()));
    d.object.push_back(X);
    d.ir.push_back(a);
    d.color.push_back(b);
  }
  return d;
}

TEST(CalibrateDepthCamera, RecoversColorFromDepthWithinOneMillimetreAndATenthOfADegree) {
  const Detections d = Simulate(16, 0.08, 3);
  const DepthCameraCalibrationResult r =
      CalibrateDepthCamera(d.object, d.ir, 640, 480, d.object, d.color, 1280, 1024, d.pairs);
  const Rigid3d truth = TrueColorFromDepth();
  const Rigid3d& got = r.calibration.color_from_depth;
  EXPECT_LT((got.t - truth.t).norm(), 1e-3) << got.t.transpose();
  EXPECT_LT(RotationErrorDeg(got.R, truth.R), 0.1);
  // Much better than the criterion in fact: a fifth of it on this noise.
  EXPECT_LT((got.t - truth.t).norm(), 2e-4);
  EXPECT_EQ(r.calibration.ir.width(), 640);
  EXPECT_EQ(r.calibration.color.width(), 1280);
  EXPECT_EQ(r.calibration.color.height(), 1024);
  EXPECT_NEAR(r.calibration.ir.fx(), 580.0, 0.5);
  EXPECT_NEAR(r.calibration.color.cx(), 642.1, 1.0);
  EXPECT_LT(r.stereo.rms, 0.15);
  EXPECT_TRUE(r.stereo.dropped.empty());
}

TEST(CalibrateDepthCamera, MatchesOpenCvStereoCalibrateOnTheSameDetections) {
  const Detections d = Simulate(12, 0.1, 11);
  const DepthCameraCalibrationResult r =
      CalibrateDepthCamera(d.object, d.ir, 640, 480, d.object, d.color, 1280, 1024, d.pairs);
  // cv::stereoCalibrate with our intrinsics held (CALIB_FIX_INTRINSIC) vs ours with fix_intrinsics: same problem.
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> a, b;
  for (std::size_t i = 0; i < d.object.size(); ++i) {
    obj.emplace_back();
    a.emplace_back();
    b.emplace_back();
    for (std::size_t k = 0; k < d.object[i].size(); ++k) {
      obj.back().emplace_back(static_cast<float>(d.object[i][k].x()), static_cast<float>(d.object[i][k].y()), 0.f);
      a.back().emplace_back(static_cast<float>(d.ir[i][k].x()), static_cast<float>(d.ir[i][k].y()));
      b.back().emplace_back(static_cast<float>(d.color[i][k].x()), static_cast<float>(d.color[i][k].y()));
    }
  }
  const CameraModel& ir = r.ir.camera;
  const CameraModel& co = r.color.camera;
  cv::Mat K1, K2, R, T, E, F;
  cv::eigen2cv(ir.K(), K1);
  cv::eigen2cv(co.K(), K2);
  const std::vector<double> d1 = ir.dist(), d2 = co.dist();
  cv::Mat D1 = cv::Mat(d1).clone(), D2 = cv::Mat(d2).clone();
  cv::stereoCalibrate(obj, a, b, K1, D1, K2, D2, cv::Size(640, 480), R, T, E, F, cv::CALIB_FIX_INTRINSIC,
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 300, 1e-16));
  StereoCalibrateOptions o;
  o.fix_intrinsics = true;
  // float corners, like OpenCV's
  auto as_float = [](std::vector<std::vector<Eigen::Vector2d>> v) {
    for (auto& view : v)
      for (auto& p : view) p = p.cast<float>().cast<double>();
    return v;
  };
  const StereoCalibrationResult ours =
      StereoCalibrateDepthColor(d.object, as_float(d.ir), as_float(d.color), ir, co, o);
  Eigen::Matrix3d Rcv;
  cv::cv2eigen(R, Rcv);
  EXPECT_LT(RotationErrorDeg(ours.right_from_left.R, Rcv), 1e-4);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ours.right_from_left.t(k), T.at<double>(k), 2e-6);
  EXPECT_EQ(ours.right.width(), 1280);
  // And the joint result is as close to the truth as OpenCV's (both well inside the criterion).
  const Rigid3d truth = TrueColorFromDepth();
  Eigen::Vector3d tcv(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  EXPECT_LT((tcv - truth.t).norm(), 1e-3);
  EXPECT_LT((r.calibration.color_from_depth.t - truth.t).norm(), 1e-3);
}

TEST(CalibrateDepthCamera, RejectsBadInput) {
  const Detections d = Simulate(5, 0.1, 5);
  EXPECT_THROW(CalibrateDepthCamera(d.object, d.ir, 640, 480, d.object, d.color, 1280, 1024, {}), CalibrationError);
  EXPECT_THROW(CalibrateDepthCamera(d.object, d.ir, 640, 480, d.object, d.color, 1280, 1024, {{0, 9}}),
               InvalidArgument);
  auto short_ir = d.ir;
  short_ir.pop_back();
  EXPECT_THROW(CalibrateDepthCamera(d.object, short_ir, 640, 480, d.object, d.color, 1280, 1024, d.pairs),
               InvalidArgument);
  // Pairs whose views share no corner (different boards).
  auto shifted = d.object;
  for (auto& v : shifted)
    for (auto& p : v) p.x() += 10.0;
  EXPECT_THROW(CalibrateDepthCamera(d.object, d.ir, 640, 480, shifted, d.color, 1280, 1024, d.pairs), CalibrationError);
}

// ---- depth correction -----------------------------------------------------------------------------------------

// A depth image (uint16 mm) of the plane of `ir_from_board` seen by the depth camera (IR shifted by offset), with
// the measured depth = bias(true Z) + Gaussian noise growing as Z^2; 0 off the plane's region.
template <typename Bias>
cv::Mat PlaneDepth(const CameraModel& ir, const Eigen::Vector2d& offset, const Rigid3d& ir_from_board, Bias bias,
                   double noise_at_1m, std::mt19937& rng) {
  DepthCameraCalibration c;
  c.ir = ir;
  c.depth_offset = offset;
  const CameraModel cam = c.DepthModel();
  std::normal_distribution<double> g(0, 1);
  cv::Mat depth(ir.height(), ir.width(), CV_16U, cv::Scalar(0));
  const Eigen::Vector3d n = ir_from_board.R.col(2);
  const double d = n.dot(ir_from_board.t);
  // The rays of the last camera asked for, kept: a fit's views share one camera, and unprojecting every pixel
  // again for each view was most of these tests' time (a minute and a half under the sanitizers).
  static std::optional<CameraModel> cached_camera;
  static std::vector<Eigen::Vector3d> cached_rays;
  static std::vector<bool> cached_valid;
  if (!cached_camera || !(*cached_camera == cam)) {
    cached_camera = cam;
    cached_rays.assign(static_cast<std::size_t>(depth.rows) * depth.cols, Eigen::Vector3d::Zero());
    cached_valid.assign(cached_rays.size(), false);
    for (int y = 0, k = 0; y < depth.rows; ++y)
      for (int x = 0; x < depth.cols; ++x, ++k) cached_valid[k] = cam.Unproject(Eigen::Vector2d(x, y), &cached_rays[k]);
  }
  for (int y = 0, k = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x, ++k) {
      if (!cached_valid[k]) continue;
      const Eigen::Vector3d& ray = cached_rays[k];
      const double z = d / n.dot(ray);
      const Eigen::Vector3d q = ir_from_board.R.transpose() * (z * ray - ir_from_board.t);
      if (!(z > 0) || std::abs(q.x()) > 0.6 || std::abs(q.y()) > 0.45) continue;  // a 1.2 x 0.9 m board
      const double zm = bias(z) + noise_at_1m * z * z * g(rng);
      depth.at<unsigned short>(y, x) = static_cast<unsigned short>(std::lround(zm * 1000));
    }
  return depth;
}

template <typename Bias>
std::vector<PlaneView> PlaneViews(const Eigen::Vector2d& offset, Bias bias, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<PlaneView> views;
  // Under the sanitizers every other distance: the same span (0.5-4 m) and code paths, half the views.
  const double step = test_support::kSanitizerBuild ? 0.7 : 0.35;
  for (double z = 0.5; z <= 4.01; z += step) {
    PlaneView v;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitY()))
                                  .matrix();
    v.ir_from_board = Rigid3d(R, Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), z));
    v.depth = PlaneDepth(IrCamera(), offset, v.ir_from_board, bias, 0.0015, rng);
    // Compare inside the board minus a 5 cm border (the border pixels mix board and background on real sensors).
    v.region_min = Eigen::Vector2d(-0.55, -0.40);
    v.region_max = Eigen::Vector2d(0.55, 0.40);
    views.push_back(v);
  }
  return views;
}

// RMS over 0.5-4 m of (measured - true) before and (corrected - true) after.
template <typename Bias>
std::pair<double, double> BiasBeforeAfter(const DepthCorrection& c, Bias bias) {
  double before = 0, after = 0;
  int n = 0;
  for (double z = 0.5; z <= 4.0 + 1e-9; z += 0.01, ++n) {
    before += (bias(z) - z) * (bias(z) - z);
    after += (c(bias(z)) - z) * (c(bias(z)) - z);
  }
  return {std::sqrt(before / n), std::sqrt(after / n)};
}

TEST(FitDepthCorrectionFromPlanes, RemovesALinearBiasWithTheKinectOffset) {
  const Eigen::Vector2d offset(-4.8, -3.9);
  auto bias = [](double z) { return 1.02 * z + 0.01; };
  const std::vector<PlaneView> views = PlaneViews(offset, bias, 1);
  for (int degree : {1, 2}) {
    DepthCorrectionOptions o;
    o.degree = degree;
    const DepthCorrectionFit fit = FitDepthCorrectionFromPlanes(views, IrCamera(), offset, o);
    const auto [before, after] = BiasBeforeAfter(fit.correction, bias);
    EXPECT_LT(after, 0.1 * before) << degree;   // the criterion: at least 90 % removed
    EXPECT_LT(after, 0.01 * before) << degree;  // in fact 99 %
    EXPECT_NEAR(fit.correction.b, 1 / 1.02, 2e-3);
    EXPECT_NEAR(fit.correction.a, -0.01 / 1.02, 2e-3);
    EXPECT_GT(fit.samples, 100000u);
    EXPECT_GT(fit.rms_before, 0.02);
    EXPECT_LT(fit.rms_after, 0.01);  // noise and 1 mm quantization only
    ASSERT_EQ(fit.view_samples.size(), views.size());
    for (std::size_t v = 0; v < views.size(); ++v) {
      EXPECT_GT(fit.view_samples[v], 1000u);
      EXPECT_LT(std::abs(fit.view_bias_after[v]), 3e-3) << v;
    }
    EXPECT_NEAR(fit.view_distance.front(), 0.5, 0.05);
    EXPECT_LT(fit.z_min, 0.6);
    EXPECT_GT(fit.z_max, 3.9);
  }
}

TEST(FitDepthCorrectionFromPlanes, QuadraticCatchesADisparitySpaceBiasBetterThanLinear) {
  // A structured-light sensor with (f b) 1.5 % off and a shifted reference: 1/Z_meas = 1.015 / Z - 0.006.
  auto bias = [](double z) { return 1.0 / (1.015 / z - 0.006); };
  const std::vector<PlaneView> views = PlaneViews(Eigen::Vector2d::Zero(), bias, 2);
  DepthCorrectionOptions lin, quad;
  lin.degree = 1;
  const auto l = BiasBeforeAfter(FitDepthCorrectionFromPlanes(views, IrCamera(), {0, 0}, lin).correction, bias);
  const auto q = BiasBeforeAfter(FitDepthCorrectionFromPlanes(views, IrCamera(), {0, 0}, quad).correction, bias);
  EXPECT_LT(q.second, 0.1 * q.first);
  EXPECT_LT(q.second, 0.5 * l.second) << "linear " << l.second << " quadratic " << q.second;
}

TEST(FitDepthCorrection, AgreesWithOpenCvLeastSquaresAndRejectsOutliers) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.5, 4.0);
  std::normal_distribution<double> g(0, 0.003);
  std::vector<double> zm, zt;
  for (int i = 0; i < 2000; ++i) {
    const double z = u(rng);
    zt.push_back(z);
    zm.push_back(0.97 * z + 0.02 * z * z - 0.015 + g(rng));
  }
  DepthCorrectionOptions o;
  o.reject_sigma = 0;
  const DepthCorrectionFit fit = FitDepthCorrection(zm.data(), zt.data(), zm.size(), o);
  cv::Mat A(static_cast<int>(zm.size()), 3, CV_64F), y(static_cast<int>(zm.size()), 1, CV_64F), x;
  for (int i = 0; i < A.rows; ++i) {
    A.at<double>(i, 0) = 1;
    A.at<double>(i, 1) = zm[static_cast<std::size_t>(i)];
    A.at<double>(i, 2) = zm[static_cast<std::size_t>(i)] * zm[static_cast<std::size_t>(i)];
    y.at<double>(i) = zt[static_cast<std::size_t>(i)];
  }
  cv::solve(A, y, x, cv::DECOMP_SVD);
  EXPECT_NEAR(fit.correction.a, x.at<double>(0), 1e-9);
  EXPECT_NEAR(fit.correction.b, x.at<double>(1), 1e-9);
  EXPECT_NEAR(fit.correction.c, x.at<double>(2), 1e-9);
  EXPECT_EQ(fit.rejected, 0u);
  // The reported standard deviations are those of the residual's scatter: a 3 mm noise over 2000 samples.
  EXPECT_GT(std::sqrt(fit.covariance(0, 0)), 1e-4);
  EXPECT_LT(std::sqrt(fit.covariance(0, 0)), 1e-2);
  EXPECT_NEAR(fit.rms_after, 0.003, 0.0005);

  // 5 % gross outliers (flying pixels) are rejected and do not move the fit.
  auto zm2 = zm;
  for (std::size_t i = 0; i < zm2.size(); i += 20) zm2[i] += 0.5;
  const DepthCorrectionFit robust = FitDepthCorrection(zm2.data(), zt.data(), zm2.size());
  EXPECT_GE(robust.rejected, 100u);
  EXPECT_NEAR(robust.correction.b, fit.correction.b, 0.01);
  EXPECT_LT(robust.rms_after, 0.004);
}

TEST(FitDepthCorrection, RejectsBadInput) {
  const std::vector<double> z{1.0, 2.0, 3.0, 4.0};
  const std::vector<double> same{2.0, 2.0, 2.0, 2.0};
  DepthCorrectionOptions o;
  o.degree = 3;
  EXPECT_THROW(FitDepthCorrection(z.data(), z.data(), 4, o), InvalidArgument);
  EXPECT_THROW(FitDepthCorrection(z.data(), z.data(), 3), CalibrationError);     // degree 2 needs 4
  EXPECT_THROW(FitDepthCorrection(same.data(), z.data(), 4), CalibrationError);  // one distinct depth
  const std::vector<double> bad{1.0, -2.0, 3.0, 4.0};
  EXPECT_THROW(FitDepthCorrection(bad.data(), z.data(), 4), InvalidArgument);
  const std::vector<double> nan{1.0, NAN, 3.0, 4.0};
  EXPECT_THROW(FitDepthCorrection(z.data(), nan.data(), 4), InvalidArgument);
  // Plane views: wrong image size, type, empty region; nothing on the plane.
  PlaneView v;
  v.depth = cv::Mat(100, 100, CV_16U, cv::Scalar(1000));
  v.ir_from_board = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
  v.region_min = Eigen::Vector2d(-1, -1);
  v.region_max = Eigen::Vector2d(1, 1);
  EXPECT_THROW(FitDepthCorrectionFromPlanes({v}, IrCamera()), InvalidArgument);
  v.depth = cv::Mat(480, 640, CV_8U, cv::Scalar(1));
  EXPECT_THROW(FitDepthCorrectionFromPlanes({v}, IrCamera()), InvalidArgument);
  v.depth = cv::Mat(480, 640, CV_16U, cv::Scalar(0));
  EXPECT_THROW(FitDepthCorrectionFromPlanes({v}, IrCamera()), CalibrationError);
  v.region_max = v.region_min;
  EXPECT_THROW(FitDepthCorrectionFromPlanes({v}, IrCamera()), InvalidArgument);
  EXPECT_THROW(FitDepthCorrectionFromPlanes({}, IrCamera()), InvalidArgument);
}

TEST(ApplyDepthCorrection, KeepsTheConventionsOfBothDepthTypes) {
  const DepthCorrection c{-0.01, 0.98, 0.004};
  cv::Mat mm = (cv::Mat_<unsigned short>(1, 5) << 0, 500, 1000, 4000, 65535);
  const cv::Mat out = ApplyDepthCorrection(mm, c);
  ASSERT_EQ(out.type(), CV_16U);
  EXPECT_EQ(out.at<unsigned short>(0), 0);  // no value stays no value
  for (int i = 1; i < 4; ++i) {
    const double z = mm.at<unsigned short>(i) * 1e-3;
    EXPECT_EQ(out.at<unsigned short>(i), std::lround(1000 * (c.a + c.b * z + c.c * z * z)));
  }
  EXPECT_EQ(out.at<unsigned short>(4), 65535);  // clipped
  cv::Mat m = (cv::Mat_<float>(1, 4) << 0.f, NAN, 1.5f, 0.005f);
  const cv::Mat outm = ApplyDepthCorrection(m, c);
  ASSERT_EQ(outm.type(), CV_32F);
  EXPECT_TRUE(std::isnan(outm.at<float>(0)));
  EXPECT_TRUE(std::isnan(outm.at<float>(1)));
  EXPECT_NEAR(outm.at<float>(2), c(1.5), 1e-6);
  EXPECT_TRUE(std::isnan(outm.at<float>(3)));  // corrected to a negative depth: no value
  EXPECT_THROW(ApplyDepthCorrection(cv::Mat(2, 2, CV_8U), c), InvalidArgument);
  EXPECT_THROW(ApplyDepthCorrection(mm, DepthCorrection{NAN, 1, 0}), InvalidArgument);
}

// ---- the calibration folder -----------------------------------------------------------------------------------

std::filesystem::path TempDir(const char* name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("stereorig_test_depth_" + std::to_string(::getpid()) + name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(DepthCalibrationFiles, RoundTripIsExact) {
  DepthCameraCalibration c;
  c.ir = IrCamera();
  c.ir.name = "ir";
  c.color = ColorCamera();
  c.color.name = "rgb";
  c.color_from_depth = TrueColorFromDepth();
  c.depth_offset = Eigen::Vector2d(-4.8, -3.9);
  c.correction = DepthCorrection{-0.0098039215686274508, 0.98039215686274506, 1.234e-4};
  const auto dir = TempDir("rt");
  SaveDepthCalibration(c, dir.string());
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "ir.yaml"));
  const DepthCameraCalibration back = LoadDepthCalibration(dir.string());
  EXPECT_TRUE(back == c);
  EXPECT_TRUE(LoadDepthCalibration((dir / "depth.yaml").string()) == c);
  // The camera files are plain camera_info: LoadCamera reads them.
  EXPECT_TRUE(LoadCamera((dir / "color.yaml").string()) == c.color);
  // The depth model is the IR model with the principal point shifted by the offset.
  const CameraModel dm = back.DepthModel();
  EXPECT_DOUBLE_EQ(dm.cx(), c.ir.cx() - 4.8);
  EXPECT_DOUBLE_EQ(dm.cy(), c.ir.cy() - 3.9);
  EXPECT_EQ(dm.dist(), c.ir.dist());
  std::filesystem::remove_all(dir);
}

TEST(DepthCalibrationFiles, BadFilesAreFormatErrorsNamingTheKey) {
  DepthCameraCalibration c;
  c.ir = IrCamera();
  c.color = ColorCamera();
  const auto dir = TempDir("bad");
  SaveDepthCalibration(c, dir.string());
  const auto depth = dir / "depth.yaml";
  std::ifstream in(depth);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto expect_error = [&](const std::string& from, const std::string& to, const std::string& key) {
    std::string text = good;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(depth) << text;
    try {
      LoadDepthCalibration(dir.string());
      ADD_FAILURE() << "no error for " << to;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error("ir_camera: ir.yaml", "ir_camera: ../ir.yaml", "ir_camera");
  expect_error("ir_camera: ir.yaml", "ir_camera: missing.yaml", "missing.yaml");
  expect_error("rotation:\n    rows: 3", "rotation:\n    rows: 2", "color_from_depth.rotation");
  expect_error("data: [1.0", "data: [9.0", "color_from_depth.rotation");  // not a rotation
  expect_error("stereorig_depth_calibration: 1", "stereorig_depth_calibration: 7", "version 7");
  expect_error("depth_offset: [", "depth_offset: [1.0, ", "depth_offset");
  expect_error("coefficients: [", "coefficients: [x, ", "coefficients");
  EXPECT_THROW(LoadDepthCalibration((dir / "nothing").string()), FormatError);
  EXPECT_THROW(LoadDepthCalibration((dir / "ir.yaml").string()), FormatError);  // a camera file, not depth.yaml
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stereorig
