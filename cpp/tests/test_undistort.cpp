// Undistortion and rectification against OpenCV's C++ functions: cv::undistortPoints (R, P),
// cv::initUndistortRectifyMap / cv::fisheye::initUndistortRectifyMap, cv::undistort / cv::remap and
// cv::getOptimalNewCameraMatrix.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/camera/undistort.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

struct TestCamera {
  std::string label;
  CameraModel cam;
  cv::Mat K;  // 3x3 CV_64F
  cv::Mat D;  // 1xN CV_64F (empty for pinhole)
  bool fisheye() const { return cam.model() == ModelId::kEquidistant; }
};

cv::Mat ToCv(const Eigen::MatrixXd& M) {
  cv::Mat out(static_cast<int>(M.rows()), static_cast<int>(M.cols()), CV_64F);
  for (int r = 0; r < M.rows(); ++r)
    for (int c = 0; c < M.cols(); ++c) out.at<double>(r, c) = M(r, c);
  return out;
}

Eigen::Matrix3d ToEigen3(const cv::Mat& M) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = M.at<double>(r, c);
  return out;
}

TestCamera MakeTestCamera(const std::string& label, ModelId id, const cv::Mat& K, const std::vector<double>& dist,
                          int w, int h) {
  TestCamera t{label, CameraModel::FromK(id, ToEigen3(K), dist, w, h), K.clone(), cv::Mat()};
  if (!dist.empty()) t.D = cv::Mat(dist, true).reshape(1, 1);
  return t;
}

// left_intrinsics.yml shipped with Debian's opencv-doc: a real 640x480 plumb_bob calibration.
TestCamera LeftIntrinsics() {
  const std::string path = std::string(STEREORIG_OPENCV_DATA) + "/left_intrinsics.yml";
  cv::FileStorage fs(path, cv::FileStorage::READ);
  EXPECT_TRUE(fs.isOpened()) << path;
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  K.convertTo(K, CV_64F);
  D.convertTo(D, CV_64F);
  const std::vector<double> dist(D.ptr<double>(), D.ptr<double>() + D.total());
  return MakeTestCamera("plumb_bob", ModelId::kPlumbBob, K, dist, static_cast<int>(fs["image_width"]),
                        static_cast<int>(fs["image_height"]));
}

// Same realistic cameras as test_models.cpp: one per model, 640x480.
std::vector<TestCamera> RealisticCameras() {
  const TestCamera left = LeftIntrinsics();
  const int w = left.cam.width(), h = left.cam.height();
  std::vector<TestCamera> cams;
  cams.push_back(MakeTestCamera("pinhole", ModelId::kPinhole, left.K, {}, w, h));
  cams.push_back(left);
  cams.push_back(MakeTestCamera("rational_polynomial", ModelId::kRationalPolynomial, left.K,
                                {1.21, 0.31, 0.0009, -0.0004, 0.0043, 1.46, 0.58, 0.041}, w, h));
  cv::Mat Kf = (cv::Mat_<double>(3, 3) << 305.0, 0, 318.4, 0, 305.0, 241.7, 0, 0, 1);
  cams.push_back(MakeTestCamera("equidistant", ModelId::kEquidistant, Kf, {-0.0102, 0.0451, -0.0412, 0.0081}, w, h));
  return cams;
}

const cv::TermCriteria kStrict(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14);

// A small stereo-rectification-like rotation and a new camera matrix: focal length scaled (less for the fisheye,
// whose field of view a pinhole image can only show in part), principal point moved.
Eigen::Matrix3d SmallRotation() { return RodriguesToMatrix(Eigen::Vector3d(0.012, -0.021, 0.0045)); }
Eigen::Matrix3d NewK(const TestCamera& c) {
  const double s = c.fisheye() ? 0.55 : 0.9;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = s * c.cam.fx();
  K(1, 1) = s * c.cam.fx();  // square pixels in the rectified image
  K(0, 2) = c.cam.cx() + 7.25;
  K(1, 2) = c.cam.cy() - 4.5;
  return K;
}

// A 33x25 grid over the whole image, corners and borders included, plus 2000 random pixels.
std::vector<cv::Point2d> TestPixels(int w, int h) {
  std::vector<cv::Point2d> px;
  for (int j = 0; j <= 24; ++j)
    for (int i = 0; i <= 32; ++i) px.emplace_back(i * (w - 1) / 32.0, j * (h - 1) / 24.0);
  px.emplace_back(-0.5, -0.5);
  px.emplace_back(w - 0.5, h - 0.5);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.5, w - 0.5), V(-0.5, h - 0.5);
  for (int i = 0; i < 2000; ++i) px.emplace_back(U(rng), V(rng));
  return px;
}

// ---- UndistortPoints == cv::undistortPoints(R, P) ---------------------------------------------

TEST(Undistort, UndistortPointsMatchesOpenCV) {
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const std::vector<cv::Point2d> px = TestPixels(c.cam.width(), c.cam.height());
    const std::size_t n = px.size();
    const Eigen::Matrix3d R = SmallRotation();
    // A ROS-style 3x4 P of a right camera (Tx = -fx' * baseline): only its left 3x3 applies to rays.
    Matrix34d P = Matrix34d::Zero();
    P.leftCols<3>() = NewK(c);
    P(0, 3) = -P(0, 0) * 0.12;
    for (int variant = 0; variant < 3; ++variant) {
      SCOPED_TRACE(variant);
      // 0: R and 3x4 P (pixels), 1: R and no P (normalized), 2: identity R and 3x3 P (pixels).
      const Eigen::Matrix3d Rv = variant == 2 ? Eigen::Matrix3d::Identity() : R;
      const Matrix34d* Pv = variant == 1 ? nullptr : &P;
      std::vector<double> ours(2 * n);
      EXPECT_EQ(c.cam.UndistortPoints(&px[0].x, n, Rv, Pv, ours.data()), 0u);
      cv::Mat cvR = ToCv(Rv), cvP;
      if (variant == 0) cvP = ToCv(P);
      if (variant == 2) cvP = ToCv(P.leftCols<3>());
      std::vector<cv::Point2d> ref;
      if (c.fisheye())
        cv::fisheye::undistortPoints(px, ref, c.K, c.D, cvR, cvP, kStrict);
      else
        cv::undistortPoints(px, ref, c.K, c.D, cvR, cvP, kStrict);
      double max_err = 0;
      for (std::size_t i = 0; i < n; ++i)
        max_err = std::max({max_err, std::abs(ours[2 * i] - ref[i].x), std::abs(ours[2 * i + 1] - ref[i].y)});
      std::cout << "[UndistortPoints vs OpenCV] " << c.label << " variant " << variant << ": max |diff| " << max_err
                << (variant == 1 ? " (normalized)" : " px") << "\n";
      // 1e-6 px; on the normalized plane (variant 1) 1e-6 px is 1e-6 / f.
      EXPECT_LT(max_err, variant == 1 ? 1e-6 / c.cam.fx() : 1e-6);
    }
  }
}

TEST(Undistort, UndistortPointsCountsFailures) {
  // A strong barrel lens, x_d = x (1 - 0.4 r^2), folds over at r^2 = 1/1.2: distorted radii beyond
  // 0.608 (326 px here) have no ray. Those pixels come back NaN and are counted.
  const CameraModel cam(ModelId::kPlumbBob, 640, 480, {536, 536, 320, 240, -0.4, 0, 0, 0, 0});
  // Beyond r = sqrt(2.5) the radial factor is negative and the map is orientation-preserving again: Newton finds
  // "rays" there, mirrored through the centre (pixel left of centre, ray to the right). They must be refused too.
  const double px[12] = {320, 240, 100, 240, 0, 0, -1500, 240, -5000, -5000, 1e6, 3e5};
  double out[12];
  const std::size_t failed = cam.UndistortPoints(px, 6, Eigen::Matrix3d::Identity(), nullptr, out);
  EXPECT_EQ(failed, 4u);
  EXPECT_TRUE(std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]) && std::isfinite(out[3]));
  EXPECT_LT(out[2], 0) << "left of centre, ray to the left";
  for (int i = 4; i < 12; ++i) EXPECT_TRUE(std::isnan(out[i])) << i;
  Eigen::Vector3d ray;
  EXPECT_FALSE(cam.Unproject(Eigen::Vector2d(-1500, 240), &ray));
  // The realistic plumb_bob of left_intrinsics.yml has no fold at all (its r^7 term is positive): even far
  // outside the image every pixel has a ray.
  const TestCamera left = LeftIntrinsics();
  EXPECT_EQ(left.cam.UndistortPoints(px, 6, Eigen::Matrix3d::Identity(), nullptr, out), 0u);
}

// ---- UndistortRectifyMap == cv::initUndistortRectifyMap ------------------------------------------

TEST(Undistort, RectifyMapMatchesOpenCV) {
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const Eigen::Matrix3d R = SmallRotation(), K1 = NewK(c);
    for (const cv::Size size : {cv::Size(c.cam.width(), c.cam.height()), cv::Size(800, 500)}) {
      cv::Mat mx, my, rx, ry;
      UndistortRectifyMap(c.cam, R, K1, size, &mx, &my);
      ASSERT_EQ(mx.type(), CV_32FC1);
      ASSERT_EQ(my.type(), CV_32FC1);
      ASSERT_EQ(mx.size(), size);
      if (c.fisheye())
        cv::fisheye::initUndistortRectifyMap(c.K, c.D, ToCv(R), ToCv(K1), size, CV_32FC1, rx, ry);
      else
        cv::initUndistortRectifyMap(c.K, c.D, ToCv(R), ToCv(K1), size, CV_32FC1, rx, ry);
      // Every ray of these new images points forward: no -1 markers from us, nothing to ignore in OpenCV.
      double max_err = 0;
      int behind = 0;
      for (int v = 0; v < size.height; ++v) {
        for (int u = 0; u < size.width; ++u) {
          if (mx.at<float>(v, u) == -1.0f && my.at<float>(v, u) == -1.0f) ++behind;
          max_err = std::max({max_err, std::abs(double(mx.at<float>(v, u)) - rx.at<float>(v, u)),
                              std::abs(double(my.at<float>(v, u)) - ry.at<float>(v, u))});
        }
      }
      std::cout << "[UndistortRectifyMap vs OpenCV] " << c.label << " " << size << ": max |diff| " << max_err
                << " px\n";
      EXPECT_EQ(behind, 0);
      EXPECT_LT(max_err, 1e-3);
    }
  }
}

TEST(Undistort, RectifyMapMarksRaysBehindTheCamera) {
  // A 64x48 view of +-39 degrees, turned 80 degrees away from the fisheye's axis: its rays span 41..119 degrees
  // off the camera's axis, so part of them point backwards and get -1.
  const TestCamera c = RealisticCameras()[3];
  Eigen::Matrix3d K1;
  K1 << 40, 0, 32, 0, 40, 24, 0, 0, 1;
  cv::Mat mx, my;
  UndistortRectifyMap(c.cam, RotationY(80.0 * std::acos(-1.0) / 180.0), K1, cv::Size(64, 48), &mx, &my);
  int behind = 0, forward = 0;
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      if (mx.at<float>(v, u) == -1.0f && my.at<float>(v, u) == -1.0f)
        ++behind;
      else
        ++forward;
    }
  }
  EXPECT_GT(behind, 0);
  EXPECT_GT(forward, 0);
  // Bad arguments.
  EXPECT_THROW(UndistortRectifyMap(c.cam, Eigen::Matrix3d::Zero(), NewK(c), cv::Size(64, 48), &mx, &my),
               InvalidArgument);
  EXPECT_THROW(
      UndistortRectifyMap(c.cam, Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero(), cv::Size(64, 48), &mx, &my),
      InvalidArgument);
  EXPECT_THROW(UndistortRectifyMap(c.cam, Eigen::Matrix3d::Identity(), NewK(c), cv::Size(0, 48), &mx, &my),
               InvalidArgument);
}

// ---- Undistort(image) == cv::undistort / cv::remap ---------------------------------------------

// Fraction of pixels whose grey levels differ by more than `tol`, and the largest difference.
double FractionOff(const cv::Mat& a, const cv::Mat& b, int tol, double* max_diff) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::minMaxLoc(diff.reshape(1), nullptr, max_diff);
  const double values = static_cast<double>(diff.total() * diff.channels());
  return static_cast<double>(cv::countNonZero(diff.reshape(1) > tol)) / values;
}

TEST(Undistort, UndistortImageMatchesOpenCV) {
  const TestCamera c = LeftIntrinsics();
  const std::string path = std::string(STEREORIG_OPENCV_DATA) + "/left01.jpg";
  for (int flags : {cv::IMREAD_GRAYSCALE, cv::IMREAD_COLOR}) {
    const cv::Mat img = cv::imread(path, flags);
    ASSERT_FALSE(img.empty()) << path;
    ASSERT_EQ(img.size(), cv::Size(640, 480));
    const cv::Mat ours = Undistort(c.cam, img);
    ASSERT_EQ(ours.size(), img.size());
    ASSERT_EQ(ours.type(), img.type());

    // The same remap with OpenCV's float maps: only the maps differ, and only by float rounding.
    cv::Mat rx, ry, ref_remap, ref_undistort;
    cv::initUndistortRectifyMap(c.K, c.D, cv::noArray(), c.K, img.size(), CV_32FC1, rx, ry);
    cv::remap(img, ref_remap, rx, ry, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    // cv::undistort itself (16-bit fixed-point maps internally: map coordinates rounded to 1/32 px).
    cv::undistort(img, ref_undistort, c.K, c.D);
    double max_remap = 0, max_undistort = 0;
    const double off_remap = FractionOff(ours, ref_remap, 1, &max_remap);
    const double off_undistort = FractionOff(ours, ref_undistort, 1, &max_undistort);
    std::cout << "[Undistort(left01.jpg, " << (flags == cv::IMREAD_COLOR ? "colour" : "grey")
              << ")] pixels off by > 1 grey level: vs cv::remap with OpenCV's maps " << 100 * off_remap << "% (max "
              << max_remap << "), vs cv::undistort " << 100 * off_undistort << "% (max " << max_undistort << ")\n";
    EXPECT_LE(off_remap, 1e-3);
    EXPECT_LE(off_undistort, 1e-3);

    // With a new K too.
    const Eigen::Matrix3d K1 = OptimalNewK(c.cam, 0.5);
    const cv::Mat ours1 = Undistort(c.cam, img, &K1);
    cv::Mat ref1;
    cv::undistort(img, ref1, c.K, c.D, ToCv(K1));
    double max1 = 0;
    EXPECT_LE(FractionOff(ours1, ref1, 1, &max1), 1e-3);
  }
  // Wrong image size for this camera, empty image.
  EXPECT_THROW(Undistort(c.cam, cv::Mat::zeros(100, 100, CV_8UC1)), InvalidArgument);
  EXPECT_THROW(Undistort(c.cam, cv::Mat()), InvalidArgument);
}

// ---- OptimalNewK vs cv::getOptimalNewCameraMatrix --------------------------------------------------

// cv::getOptimalNewCameraMatrix samples its 9x9 grid at x * width / 8, i.e. over [0, width] x [0, height]: one
// pixel beyond the last pixel centre (width - 1), on the right and bottom only. OptimalNewK samples the pixel
// centres [0, width - 1] x [0, height - 1], the span its (new_size - 1) / box scaling maps onto. With
// left_intrinsics that convention alone moves fx fy cx cy by 0.5..1.2 px (at alpha 0: 0.88 1.18 0.64 0.56 px;
// see the printout), and it makes OpenCV's alpha = 0 matrix sample up to 1.1 px beyond the source image at
// the right and bottom edges (ours: 0.12 px, the border's bulge between grid points; see the next test).
// Passing OpenCV the image size (width - 1, height - 1) makes it sample exactly our grid (it uses that size
// for nothing else), so OpenCV's own arithmetic is checked tightly: what remains is its approximate
// undistortion (5 fixed iterations, float32 grid points), measured below 0.004 px; the bound is 0.02 px.
TEST(Undistort, UndistorterMatchesOpenCVRemap) {
  // Maps built once, frames remapped through fixed-point maps: the same pixels as cv::remap with OpenCV's own
  // float maps (which cv::remap turns into the same 1/32-px fixed point internally).
  const std::string path = std::string(STEREORIG_OPENCV_DATA) + "/left01.jpg";
  const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty()) << path;
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const Eigen::Matrix3d K1 = NewK(c);
    const Undistorter undistort(c.cam, SmallRotation(), K1, img.size());
    cv::Mat rx, ry, ref;
    if (c.fisheye())
      cv::fisheye::initUndistortRectifyMap(c.K, c.D, ToCv(SmallRotation()), ToCv(K1), img.size(), CV_32FC1, rx, ry);
    else
      cv::initUndistortRectifyMap(c.K, c.D, ToCv(SmallRotation()), ToCv(K1), img.size(), CV_32FC1, rx, ry);
    cv::remap(img, ref, rx, ry, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    const cv::Mat out = undistort(img);
    cv::Mat diff;
    cv::absdiff(out, ref, diff);
    double max_diff;
    cv::minMaxLoc(diff, nullptr, &max_diff);
    EXPECT_LE(max_diff, 1.0);
    EXPECT_LE(cv::countNonZero(diff), static_cast<int>(diff.total() / 1000));
    EXPECT_THROW(undistort(cv::Mat(10, 10, CV_8UC1)), InvalidArgument);
  }
}

TEST(Undistort, OptimalNewKAgreesWithOpenCV) {
  const TestCamera c = LeftIntrinsics();
  const int w = c.cam.width(), h = c.cam.height();
  const cv::Size size(w, h);
  for (double alpha : {0.0, 0.5, 1.0}) {
    SCOPED_TRACE(alpha);
    cv::Rect roi, cv_roi, cv_roi_plain;
    const Eigen::Matrix3d K1 = OptimalNewK(c.cam, alpha, cv::Size(), &roi);
    const Eigen::Matrix3d ref =
        ToEigen3(cv::getOptimalNewCameraMatrix(c.K, c.D, cv::Size(w - 1, h - 1), alpha, size, &cv_roi));
    const Eigen::Matrix3d plain = ToEigen3(cv::getOptimalNewCameraMatrix(c.K, c.D, size, alpha, size, &cv_roi_plain));
    const auto fc = [](const Eigen::Matrix3d& K) { return Eigen::Vector4d(K(0, 0), K(1, 1), K(0, 2), K(1, 2)); };
    const Eigen::Vector4d ours = fc(K1), theirs = fc(ref), theirs_plain = fc(plain);
    std::cout << std::setprecision(6) << "[OptimalNewK alpha " << alpha << "] ours fx fy cx cy " << ours.transpose()
              << " roi " << roi << "\n    OpenCV (same grid)        " << theirs.transpose() << " roi " << cv_roi
              << "  diff " << (ours - theirs).cwiseAbs().maxCoeff() << " px\n    OpenCV (its [0, w] grid)  "
              << theirs_plain.transpose() << " roi " << cv_roi_plain << "  diff " << (ours - theirs_plain).transpose()
              << " px\n";
    EXPECT_EQ(K1(0, 1), 0);
    EXPECT_EQ(K1(1, 0), 0);
    EXPECT_EQ(K1(2, 2), 1);
    EXPECT_LT((ours - theirs).cwiseAbs().maxCoeff(), 0.02);
    // ROI: OpenCV rounds the box's corner and size, we take ceil/floor of its edges: within a pixel.
    EXPECT_LE(std::abs(roi.x - cv_roi.x), 1);
    EXPECT_LE(std::abs(roi.y - cv_roi.y), 1);
    EXPECT_LE(std::abs(roi.width - cv_roi.width), 1);
    EXPECT_LE(std::abs(roi.height - cv_roi.height), 1);
    // Against OpenCV's own grid the ROI still agrees within a few pixels.
    EXPECT_LE(std::abs(roi.x - cv_roi_plain.x), 3);
    EXPECT_LE(std::abs(roi.y - cv_roi_plain.y), 3);
    EXPECT_LE(std::abs(roi.width - cv_roi_plain.width), 3);
    EXPECT_LE(std::abs(roi.height - cv_roi_plain.height), 3);
  }
}

TEST(Undistort, OptimalNewKMeansWhatItSays) {
  const TestCamera c = LeftIntrinsics();
  const int w = c.cam.width(), h = c.cam.height();
  // alpha = 0: every pixel of the new image samples inside the source image. Between the 9x9 sample points the
  // image border bulges by up to ~0.12 px, so "inside" is the outer pixel edge [-0.5, size - 0.5].
  {
    const Eigen::Matrix3d K0 = OptimalNewK(c.cam, 0.0);
    cv::Mat mx, my;
    UndistortRectifyMap(c.cam, Eigen::Matrix3d::Identity(), K0, cv::Size(w, h), &mx, &my);
    double worst = 0;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const double x = mx.at<float>(v, u), y = my.at<float>(v, u);
        worst = std::max({worst, -x, x - (w - 1), -y, y - (h - 1)});
      }
    std::cout << "[OptimalNewK alpha 0] new pixels sample at most " << worst
              << " px outside the source pixel centres\n";
    EXPECT_LT(worst, 0.5);
  }
  // alpha = 1: every source pixel (its border, densely) lands inside the new image.
  {
    const Eigen::Matrix3d K1 = OptimalNewK(c.cam, 1.0);
    Matrix34d P = Matrix34d::Zero();
    P.leftCols<3>() = K1;
    std::vector<double> border;
    for (int u = 0; u < w; ++u) border.insert(border.end(), {double(u), 0.0, double(u), double(h - 1)});
    for (int v = 0; v < h; ++v) border.insert(border.end(), {0.0, double(v), double(w - 1), double(v)});
    std::vector<double> out(border.size());
    ASSERT_EQ(c.cam.UndistortPoints(border.data(), border.size() / 2, Eigen::Matrix3d::Identity(), &P, out.data()), 0u);
    double worst = 0;
    for (std::size_t i = 0; i < out.size(); i += 2)
      worst = std::max({worst, -out[i], out[i] - (w - 1), -out[i + 1], out[i + 1] - (h - 1)});
    std::cout << "[OptimalNewK alpha 1] source border lands at most " << worst << " px outside the new image\n";
    EXPECT_LT(worst, 0.5);
  }
  // A different new size scales the result; bad alpha and an unsized camera are rejected.
  const Eigen::Matrix3d Ka = OptimalNewK(c.cam, 0.5), Kb = OptimalNewK(c.cam, 0.5, cv::Size(2 * w - 1, 2 * h - 1));
  EXPECT_NEAR(Kb(0, 0), 2 * Ka(0, 0), 1e-9);
  EXPECT_NEAR(Kb(0, 2), 2 * Ka(0, 2), 1e-9);
  EXPECT_THROW(OptimalNewK(c.cam, -0.1), InvalidArgument);
  EXPECT_THROW(OptimalNewK(c.cam, 1.5), InvalidArgument);
  EXPECT_THROW(OptimalNewK(CameraModel(), 0.0), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
