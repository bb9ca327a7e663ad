// Stereo rectification against OpenCV's C++ functions (cv::stereoRectify, cv::initUndistortRectifyMap,
// cv::stereoRectifyUncalibrated) and against geometry: rectified projections of known 3-D points share rows,
// Q triangulates them back, and the independent judgement on OpenCV's own stereo set.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/rectify.h"

namespace stereorig {
namespace {

cv::Mat ToCv(const Eigen::MatrixXd& M) {
  cv::Mat out(static_cast<int>(M.rows()), static_cast<int>(M.cols()), CV_64F);
  for (int r = 0; r < M.rows(); ++r)
    for (int c = 0; c < M.cols(); ++c) out.at<double>(r, c) = M(r, c);
  return out;
}

Eigen::MatrixXd ToEigen(const cv::Mat& M_in) {
  cv::Mat M;
  M_in.convertTo(M, CV_64F);
  Eigen::MatrixXd out(M.rows, M.cols);
  for (int r = 0; r < M.rows; ++r)
    for (int c = 0; c < M.cols; ++c) out(r, c) = M.at<double>(r, c);
  return out;
}

// max |a - b| / max |b|: the relative error of a matrix as a whole.
double RelativeError(const Eigen::MatrixXd& ours, const Eigen::MatrixXd& ref) {
  return (ours - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

PixelRect FromCv(const cv::Rect& r) { return PixelRect{r.x, r.y, r.width, r.height}; }

std::ostream& operator<<(std::ostream& os, const PixelRect& r) {
  return os << "[" << r.width << " x " << r.height << " from (" << r.x << ", " << r.y << ")]";
}

// A camera both for us and for OpenCV (K and distortion in OpenCV's order).
struct RigCamera {
  CameraModel cam;
  cv::Mat K, D;
};

RigCamera MakeCamera(ModelId id, double fx, double fy, double cx, double cy, const std::vector<double>& dist, int w,
                     int h) {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  RigCamera c{CameraModel::FromK(id, K, dist, w, h), ToCv(K), cv::Mat()};
  c.D = dist.empty() ? cv::Mat::zeros(1, 5, CV_64F) : cv::Mat(dist, true).reshape(1, 1);
  return c;
}

struct CvRectification {
  cv::Mat R1, R2, P1, P2, Q;
  cv::Rect roi1, roi2;
};

CvRectification OpenCVRectify(const RigCamera& l, const RigCamera& r, const Rigid3d& rl, cv::Size size,
                              const StereoRectifyOptions& o) {
  CvRectification out;
  const cv::Size new_size(o.new_width, o.new_height);
  cv::stereoRectify(l.K, l.D, r.K, r.D, size, ToCv(rl.R), ToCv(rl.t), out.R1, out.R2, out.P1, out.P2, out.Q,
                    o.zero_disparity ? cv::CALIB_ZERO_DISPARITY : 0, o.alpha, new_size, &out.roi1, &out.roi2);
  return out;
}

// Worst relative error of ours against OpenCV over P1, P2, Q (R1, R2 absolute); ROIs compared exactly.
struct Parity {
  double rotation = 0, projection = 0;
  int roi_mismatch = 0;
};

Parity Compare(const StereoRectifyResult& ours, const CvRectification& cv) {
  Parity p;
  const StereoRectification& r = ours.rectification;
  p.rotation = std::max((r.R1 - ToEigen(cv.R1)).cwiseAbs().maxCoeff(), (r.R2 - ToEigen(cv.R2)).cwiseAbs().maxCoeff());
  p.projection = std::max(
      {RelativeError(r.P1, ToEigen(cv.P1)), RelativeError(r.P2, ToEigen(cv.P2)), RelativeError(r.Q, ToEigen(cv.Q))});
  p.roi_mismatch = (ours.roi1 != FromCv(cv.roi1)) + (ours.roi2 != FromCv(cv.roi2));
  return p;
}

// ---- parity with cv::stereoRectify --------------------------------------------------------------------------

// Synthetic rigs with distortion mild enough that OpenCV's own undistortion (5 fixed-point iterations inside
// cv::stereoRectify) converges to ~1e-6 px: what remains is OpenCV's float32 intermediate points (~1e-7).
TEST(StereoRectify, MatchesOpenCVOnSyntheticRigs) {
  const int w = 640, h = 480;
  struct Rig {
    const char* label;
    RigCamera left, right;
    Rigid3d right_from_left;
    bool knife_edge = false;
  };
  const Eigen::Matrix3d small_turn = EulerToMatrix(0.012, -0.031, 0.008);
  std::vector<Rig> rigs;
  rigs.push_back({"horizontal plumb_bob",
                  MakeCamera(ModelId::kPlumbBob, 531.2, 529.8, 322.4, 241.7, {-0.09, 0.03, 0.0011, -0.0007, 0.0}, w, h),
                  MakeCamera(ModelId::kPlumbBob, 525.1, 524.3, 311.9, 236.2, {-0.08, 0.02, -0.0004, 0.0009, 0.0}, w, h),
                  Rigid3d(small_turn, Eigen::Vector3d(-0.12, 0.004, -0.003))});
  rigs.push_back({"horizontal rational, right camera at -x",
                  MakeCamera(ModelId::kRationalPolynomial, 602.0, 600.5, 330.0, 250.0,
                             {0.21, 0.05, 0.0005, -0.0003, 0.001, 0.28, 0.07, 0.002}, w, h),
                  MakeCamera(ModelId::kRationalPolynomial, 598.0, 597.0, 305.0, 228.0,
                             {0.18, 0.04, -0.0002, 0.0004, 0.0, 0.25, 0.06, 0.0}, w, h),
                  Rigid3d(small_turn.transpose(), Eigen::Vector3d(0.2, -0.006, 0.01))});
  rigs.push_back({"vertical plumb_bob",
                  MakeCamera(ModelId::kPlumbBob, 531.2, 529.8, 322.4, 241.7, {-0.09, 0.03, 0.0011, -0.0007, 0.0}, w, h),
                  MakeCamera(ModelId::kPlumbBob, 545.0, 543.0, 330.5, 250.5, {-0.07, 0.01, 0.0, 0.0, 0.0}, w, h),
                  Rigid3d(EulerToMatrix(-0.02, 0.015, 0.03), Eigen::Vector3d(0.005, -0.1, 0.002))});
  rigs.push_back({"horizontal pinhole, no rotation", MakeCamera(ModelId::kPinhole, 500, 500, 319.5, 239.5, {}, w, h),
                  MakeCamera(ModelId::kPinhole, 500, 500, 319.5, 239.5, {}, w, h),
                  Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1, 0, 0)), true});
  Parity worst;
  int cases = 0;
  for (const Rig& rig : rigs) {
    for (double alpha : {-1.0, 0.0, 0.25, 1.0}) {
      for (bool zero_disparity : {true, false}) {
        for (cv::Size new_size : {cv::Size(0, 0), cv::Size(800, 560)}) {
          SCOPED_TRACE(std::string(rig.label) + " alpha " + std::to_string(alpha) + " zero_disparity " +
                       std::to_string(zero_disparity) + " new size " + std::to_string(new_size.width));
          StereoRectifyOptions o;
          o.alpha = alpha;
          o.zero_disparity = zero_disparity;
          o.new_width = new_size.width;
          o.new_height = new_size.height;
          const StereoRectifyResult ours = StereoRectify(rig.left.cam, rig.right.cam, rig.right_from_left, o);
          const CvRectification theirs = OpenCVRectify(rig.left, rig.right, rig.right_from_left, cv::Size(w, h), o);
          const Parity p = Compare(ours, theirs);
          EXPECT_LT(p.rotation, 1e-12);
          EXPECT_LT(p.projection, 1e-6);
          if (rig.knife_edge) {
            // No lens, no rotation: inner box == outer box with every edge on an integer pixel, where OpenCV's
            // float32 rectangles round either way; ours are the exact answer (alpha 1: the whole image).
            for (const auto& pair :
                 {std::make_pair(ours.roi1, FromCv(theirs.roi1)), std::make_pair(ours.roi2, FromCv(theirs.roi2))}) {
              EXPECT_LE(std::abs(pair.first.x - pair.second.x), 1);
              EXPECT_LE(std::abs(pair.first.width - pair.second.width), 1);
              EXPECT_LE(std::abs(pair.first.height - pair.second.height), 1);
            }
            if (alpha == 1.0 && new_size.width == 0) {
              EXPECT_EQ(ours.roi1, (PixelRect{0, 0, w, h}));
            }
          } else {
            EXPECT_EQ(ours.roi1, FromCv(theirs.roi1));
            EXPECT_EQ(ours.roi2, FromCv(theirs.roi2));
            worst.roi_mismatch += p.roi_mismatch;
          }
          // alpha 0: only valid pixels, the ROIs cover the whole new image.
          if (alpha == 0.0) {
            EXPECT_EQ(ours.roi1, (PixelRect{0, 0, ours.width, ours.height}));
            EXPECT_EQ(ours.roi2, (PixelRect{0, 0, ours.width, ours.height}));
          }
          EXPECT_EQ(ours.vertical, std::string(rig.label).rfind("vertical", 0) == 0);
          worst.rotation = std::max(worst.rotation, p.rotation);
          worst.projection = std::max(worst.projection, p.projection);
          ++cases;
        }
      }
    }
  }
  std::cout << "[StereoRectify vs cv::stereoRectify, " << cases << " synthetic cases] R1 R2 max |diff| "
            << worst.rotation << ", P1 P2 Q max relative diff " << worst.projection << ", ROI mismatches "
            << worst.roi_mismatch << " (outside the knife-edge pinhole rig)\n";
}

// ---- geometry: rectified rows are epipolar lines, Q triangulates ----------------------------------------

struct GeometryCase {
  const char* label;
  CameraModel left, right;
  Rigid3d right_from_left;
};

std::vector<GeometryCase> GeometryCases() {
  const int w = 640, h = 480;
  const auto cam = [&](ModelId id, double f, double cx, double cy, std::vector<double> d) {
    Eigen::Matrix3d K;
    K << f, 0, cx, 0, f * 1.002, cy, 0, 0, 1;
    return CameraModel::FromK(id, K, d, w, h);
  };
  const Eigen::Matrix3d turn = EulerToMatrix(0.03, -0.05, 0.02);
  return {
      {"plumb_bob (opencv-doc-like)", cam(ModelId::kPlumbBob, 536, 342, 236, {-0.266, -0.039, 0.0018, -0.0003, 0.238}),
       cam(ModelId::kPlumbBob, 530, 330, 245, {-0.25, 0.02, 0.0, 0.001, 0.1}),
       Rigid3d(turn, Eigen::Vector3d(-0.1, 0.002, 0.004))},
      {"rational_polynomial",
       cam(ModelId::kRationalPolynomial, 600, 320, 240, {1.21, 0.31, 0.0009, -0.0004, 0.0043, 1.46, 0.58, 0.041}),
       cam(ModelId::kRationalPolynomial, 610, 325, 235, {1.1, 0.3, 0.0, 0.0, 0.0, 1.4, 0.5, 0.03}),
       Rigid3d(turn.transpose(), Eigen::Vector3d(-0.25, -0.01, 0.02))},
      {"equidistant, vertical", cam(ModelId::kEquidistant, 300, 318, 242, {0.05, -0.01, 0.002, -0.0005}),
       cam(ModelId::kEquidistant, 305, 322, 238, {0.04, -0.008, 0.001, 0.0}),
       Rigid3d(turn, Eigen::Vector3d(0.004, -0.08, 0.003))},
  };
}

TEST(StereoRectify, RectifiedPointsShareRowsAndQTriangulates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  double worst_row_all = 0, worst_point_all = 0;
  for (const GeometryCase& g : GeometryCases()) {
    SCOPED_TRACE(g.label);
    for (double alpha : {-1.0, 0.0, 1.0}) {
      for (bool zero_disparity : {true, false}) {
        StereoRectifyOptions o;
        o.alpha = alpha;
        o.zero_disparity = zero_disparity;
        const StereoRectifyResult rect = StereoRectify(g.left, g.right, g.right_from_left, o);
        const StereoRectification& r = rect.rectification;
        const int axis = rect.vertical ? 1 : 0, across = 1 - axis;
        double worst_row = 0, worst_point = 0;
        int used = 0;
        for (int i = 0; i < 400; ++i) {
          const Eigen::Vector3d X(0.8 * uni(rng), 0.6 * uni(rng), 2.0 + 1.5 * uni(rng));  // left camera frame
          Eigen::Vector2d a, b;
          if (!g.left.Project(X, &a) || !g.right.Project(g.right_from_left * X, &b)) continue;
          if (a.x() < 0 || a.y() < 0 || a.x() > 639 || a.y() > 479 || b.x() < 0 || b.y() < 0 || b.x() > 639 ||
              b.y() > 479)
            continue;
          double ra[2], rb[2];
          ASSERT_EQ(g.left.UndistortPoints(a.data(), 1, r.R1, &r.P1, ra), 0u);
          ASSERT_EQ(g.right.UndistortPoints(b.data(), 1, r.R2, &r.P2, rb), 0u);
          worst_row = std::max(worst_row, std::abs(ra[across] - rb[across]));
          // Q (x, y, d, 1) -> the point in the left rectified frame.
          const Eigen::Vector4d hq = r.Q * Eigen::Vector4d(ra[0], ra[1], ra[axis] - rb[axis], 1.0);
          worst_point = std::max(worst_point, (hq.head<3>() / hq[3] - r.R1 * X).norm());
          ++used;
        }
        ASSERT_GT(used, 100);
        worst_row_all = std::max(worst_row_all, worst_row);
        worst_point_all = std::max(worst_point_all, worst_point);
        EXPECT_LT(worst_row, 1e-6) << "alpha " << alpha;
        EXPECT_LT(worst_point, 1e-6) << "alpha " << alpha;
        // The right view's P carries f' times the rectified baseline, whose length is |T|.
        EXPECT_NEAR(std::abs(r.P2(axis, 3)), r.P1(0, 0) * g.right_from_left.t.norm(), 1e-9 * r.P1(0, 0));
        EXPECT_EQ(r.P2(across, 3), 0.0);
      }
    }
  }
  std::cout << "[synthetic rigs, 3 models x 3 alphas x 2 zero_disparity] rectified disparity across the baseline "
            << "max " << worst_row_all << " px; Q-triangulated points off by max " << worst_point_all << " m\n";
}

// ---- maps and image pairs against cv::initUndistortRectifyMap / cv::remap --------------------------------

TEST(StereoRectifier, MapsAndImagesMatchOpenCV) {
  const std::string data = STEREORIG_OPENCV_DATA;
  const cv::Mat left_img = cv::imread(data + "/left01.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right_img = cv::imread(data + "/right01.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left_img.empty());
  ASSERT_FALSE(right_img.empty());
  const RigCamera l =
      MakeCamera(ModelId::kPlumbBob, 536, 536, 342, 236, {-0.266, -0.039, 0.0018, -0.0003, 0.238}, 640, 480);
  const RigCamera r = MakeCamera(ModelId::kPlumbBob, 530, 530, 330, 245, {-0.25, 0.02, 0.0, 0.001, 0.1}, 640, 480);
  const Rigid3d rl(EulerToMatrix(0.01, -0.02, 0.005), Eigen::Vector3d(-0.1, 0.002, 0.001));
  for (double alpha : {-1.0, 0.0, 1.0}) {
    SCOPED_TRACE(alpha);
    StereoRectifyOptions o;
    o.alpha = alpha;
    const StereoRectifier rectifier(l.cam, r.cam, rl, o);
    const StereoRectification& rect = rectifier.rectification().rectification;
    const cv::Size size(rectifier.rectification().width, rectifier.rectification().height);
    cv::Mat lx, ly, rx, ry;
    cv::initUndistortRectifyMap(l.K, l.D, ToCv(rect.R1), ToCv(rect.P1), size, CV_32FC1, lx, ly);
    cv::initUndistortRectifyMap(r.K, r.D, ToCv(rect.R2), ToCv(rect.P2), size, CV_32FC1, rx, ry);
    double worst = 0;
    const std::pair<const cv::Mat*, const cv::Mat*> maps[] = {{&rectifier.left().map_x(), &lx},
                                                              {&rectifier.left().map_y(), &ly},
                                                              {&rectifier.right().map_x(), &rx},
                                                              {&rectifier.right().map_y(), &ry}};
    for (const auto& pair : maps) {
      cv::Mat diff;
      cv::absdiff(*pair.first, *pair.second, diff);
      // Only where the source pixel is inside the image (outside, OpenCV's polynomial and ours may both be
      // far off the image and are irrelevant).
      cv::Mat inside = (*pair.second >= -1) & (*pair.second <= 640);
      double m = 0;
      cv::minMaxLoc(diff, nullptr, &m, nullptr, nullptr, inside);
      worst = std::max(worst, m);
    }
    std::cout << "[StereoRectifier maps vs cv::initUndistortRectifyMap] alpha " << alpha << ": max |diff| " << worst
              << " px\n";
    EXPECT_LT(worst, 1e-3);
    // The pair: the same pixels as cv::remap through OpenCV's maps (up to 1/32-px rounding of the maps).
    const auto [lo, ro] = rectifier(left_img, right_img);
    cv::Mat lref, rref;
    cv::remap(left_img, lref, lx, ly, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::remap(right_img, rref, rx, ry, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    for (const auto& pair : {std::make_pair(lo, lref), std::make_pair(ro, rref)}) {
      cv::Mat diff;
      cv::absdiff(pair.first, pair.second, diff);
      double m = 0;
      cv::minMaxLoc(diff, nullptr, &m);
      EXPECT_LE(m, 1.0);
      EXPECT_LE(cv::countNonZero(diff), static_cast<int>(diff.total() / 500));
    }
    // StereoRectifyMaps gives the same maps.
    cv::Mat mx, my;
    StereoRectifyMaps(r.cam, rectifier.rectification(), 1, &mx, &my);
    EXPECT_EQ(cv::norm(mx, rectifier.right().map_x(), cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(my, rectifier.right().map_y(), cv::NORM_INF), 0.0);
    EXPECT_THROW(rectifier(left_img, cv::Mat(100, 100, CV_8UC1)), InvalidArgument);
    EXPECT_THROW(rectifier(cv::Mat(100, 100, CV_8UC1), cv::Mat(100, 100, CV_8UC1)), InvalidArgument);
  }
}

// ---- ROS camera_info --------------------------------------------------------------------------------------

TEST(StereoRectify, RosCameraInfoCarriesRAndP) {
  const RigCamera l = MakeCamera(ModelId::kPlumbBob, 536, 536, 342, 236, {-0.2, 0.05, 0, 0, 0}, 640, 480);
  const RigCamera r = MakeCamera(ModelId::kPlumbBob, 530, 530, 330, 245, {-0.2, 0.04, 0, 0, 0}, 640, 480);
  const double B = 0.12;  // right camera 12 cm to the right of the left one: T = right_from_left.t = (-B, 0, 0)
  const Rigid3d rl(EulerToMatrix(0.01, 0.02, -0.01), -(EulerToMatrix(0.01, 0.02, -0.01) * Eigen::Vector3d(B, 0, 0)));
  const StereoRectifyResult rect = StereoRectify(l.cam, r.cam, rl);
  const auto [left, right] = RosRectifiedCameras(l.cam, r.cam, rect);
  EXPECT_EQ(left.rectification(), rect.rectification.R1);
  EXPECT_EQ(right.rectification(), rect.rectification.R2);
  EXPECT_EQ(left.projection(), rect.rectification.P1);
  EXPECT_EQ(right.projection(), rect.rectification.P2);
  EXPECT_EQ(left.projection()(0, 3), 0.0);
  const double fx = right.projection()(0, 0);
  EXPECT_NEAR(right.projection()(0, 3), -fx * B, 1e-12 * fx);  // camera_info Tx = -fx' B
  EXPECT_EQ(right.projection()(1, 3), 0.0);
  EXPECT_EQ(right.params(), r.cam.params());  // the lens itself is untouched
  // And that is what OpenCV writes in P2.
  const CvRectification cv = OpenCVRectify(l, r, rl, cv::Size(640, 480), StereoRectifyOptions{});
  EXPECT_NEAR(right.projection()(0, 3), cv.P2.at<double>(0, 3), 1e-6 * fx * B);
}

// ---- OpenCV's stereo set: detection, OpenCV's own calibration, the judgement ---------------------

using Corners = std::vector<std::vector<cv::Point2f>>;  // per pair, 54 corners

// OpenCV's own calibration of the rig (cv::stereoCalibrate as stereo_calib.cpp calls it).
struct DocCalibration {
  int window = 0;  // cornerSubPix half window of its input corners
  cv::Mat K1, D1, K2, D2, R, T;
  double rms = 0;
};

struct DocSet {
  // cornerSubPix half windows: 5 for judging (the judge), 11 as stereo_calib.cpp, 7 the issue's
  // "better corners".
  std::map<int, std::pair<Corners, Corners>> corners;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<DocCalibration> calibrations;  // from the 11 and the 7 corners
  cv::Size size;
  const Corners& left(int window) const { return corners.at(window).first; }
  const Corners& right(int window) const { return corners.at(window).second; }
};

DocCalibration CalibrateLikeStereoCalibSample(const DocSet& s, int window) {
  DocCalibration c;
  c.window = window;
  c.K1 = cv::initCameraMatrix2D(s.object, s.left(window), s.size, 0);
  c.K2 = cv::initCameraMatrix2D(s.object, s.right(window), s.size, 0);
  cv::Mat E, F;
  c.rms = cv::stereoCalibrate(s.object, s.left(window), s.right(window), c.K1, c.D1, c.K2, c.D2, s.size, c.R, c.T, E, F,
                              cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST + cv::CALIB_USE_INTRINSIC_GUESS +
                                  cv::CALIB_SAME_FOCAL_LENGTH + cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 +
                                  cv::CALIB_FIX_K4 + cv::CALIB_FIX_K5,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  return c;
}

// Detects the 9x6 board in each opencv-doc pair (the pairs of stereo_calib.xml) and calibrates the rig as
// OpenCV's stereo_calib.cpp sample does (same flags), once per test process.
const DocSet& OpenCVDocSet() {
  static const DocSet set = [] {
    DocSet s;
    const cv::Size pattern(9, 6);
    const std::string data = STEREORIG_OPENCV_DATA;
    const int windows[] = {5, 7, 11};
    for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
      std::vector<cv::Point2f> found[2];
      cv::Mat images[2];
      bool ok = true;
      for (int k = 0; k < 2 && ok; ++k) {
        char name[32];
        std::snprintf(name, sizeof(name), "/%s%02d.jpg", k == 0 ? "left" : "right", i);
        images[k] = cv::imread(data + name, cv::IMREAD_GRAYSCALE);
        if (images[k].empty()) ADD_FAILURE() << "missing " << data + name;
        s.size = images[k].size();
        ok = !images[k].empty() &&
             cv::findChessboardCorners(images[k], pattern, found[k],
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      }
      if (!ok) continue;
      for (int win : windows) {
        std::vector<cv::Point2f> refined[2] = {found[0], found[1]};
        for (int k = 0; k < 2; ++k)
          cv::cornerSubPix(images[k], refined[k], cv::Size(win, win), cv::Size(-1, -1),
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
        s.corners[win].first.push_back(refined[0]);
        s.corners[win].second.push_back(refined[1]);
      }
      std::vector<cv::Point3f> obj;
      for (int y = 0; y < pattern.height; ++y)
        for (int x = 0; x < pattern.width; ++x) obj.emplace_back(0.025f * x, 0.025f * y, 0.0f);
      s.object.push_back(obj);
    }
    for (int win : {11, 7}) s.calibrations.push_back(CalibrateLikeStereoCalibSample(s, win));
    return s;
  }();
  return set;
}

RigCamera DocCamera(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
  const Eigen::MatrixXd k = ToEigen(K);
  // stereoCalibrate returns 14 coefficients (k1 k2 p1 p2 k3 k4 k5 k6, then thin-prism and tilt terms, which
  // its flags leave at zero): the first 8 are the rational_polynomial model.
  const Eigen::MatrixXd d = ToEigen(D.reshape(1, 1));
  EXPECT_GE(d.size(), 8);
  for (Eigen::Index i = 8; i < d.size(); ++i) EXPECT_EQ(d(0, i), 0.0);
  std::vector<double> dist(d.data(), d.data() + std::min<Eigen::Index>(8, d.size()));
  RigCamera c{CameraModel::FromK(ModelId::kRationalPolynomial, k, dist, size.width, size.height), K.clone(), D.clone()};
  return c;
}

// Vertical disparity of the judging corners ((5, 5) window) rectified through (R1, P1), (R2, P2) with
// cv::undistortPoints, iterated to convergence (its default 5 iterations leave up to ~0.05 px at the image
// corners with this lens).
struct VerticalDisparity {
  double mean_rms = 0;  // RMS over the pairs of each pair's mean vertical disparity
  double rms = 0;       // RMS over all corners
  double max = 0;
};

VerticalDisparity Judge(const DocSet& s, const DocCalibration& c, const cv::Mat& R1, const cv::Mat& P1,
                        const cv::Mat& R2, const cv::Mat& P2) {
  const cv::TermCriteria strict(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14);
  VerticalDisparity v;
  double sum_mean2 = 0, sum2 = 0;
  std::size_t count = 0;
  const Corners& left = s.left(5);
  const Corners& right = s.right(5);
  for (std::size_t i = 0; i < left.size(); ++i) {
    std::vector<cv::Point2f> a, b;
    cv::undistortPoints(left[i], a, c.K1, c.D1, R1, P1, strict);
    cv::undistortPoints(right[i], b, c.K2, c.D2, R2, P2, strict);
    double sum = 0;
    for (std::size_t j = 0; j < a.size(); ++j) {
      const double dy = static_cast<double>(a[j].y) - b[j].y;
      sum += dy;
      sum2 += dy * dy;
      v.max = std::max(v.max, std::abs(dy));
    }
    const double mean = sum / a.size();
    sum_mean2 += mean * mean;
    count += a.size();
  }
  v.mean_rms = std::sqrt(sum_mean2 / left.size());
  v.rms = std::sqrt(sum2 / count);
  return v;
}

TEST(StereoRectify, OpenCVDocSetJudgedIndependently) {
  const DocSet& s = OpenCVDocSet();
  ASSERT_EQ(s.left(5).size(), 13u);
  for (const DocCalibration& c : s.calibrations) {
    SCOPED_TRACE("calibration from (" + std::to_string(c.window) + ", " + std::to_string(c.window) + ") corners");
    const RigCamera l = DocCamera(c.K1, c.D1, s.size), r = DocCamera(c.K2, c.D2, s.size);
    const Rigid3d rl(ToEigen(c.R), ToEigen(c.T));
    std::cout << std::setprecision(4) << "[opencv-doc set] cv::stereoCalibrate on (" << c.window << ", " << c.window
              << ") corners: RMS " << c.rms << " px, baseline " << rl.t.norm() << " m\n";
    EXPECT_LT(c.rms, 1.0);
    for (double alpha : {-1.0, 0.0, 1.0}) {
      SCOPED_TRACE(alpha);
      StereoRectifyOptions o;
      o.alpha = alpha;
      const StereoRectifyResult ours = StereoRectify(l.cam, r.cam, rl, o);
      const CvRectification theirs = OpenCVRectify(l, r, rl, s.size, o);
      const StereoRectification& q = ours.rectification;
      const VerticalDisparity vo = Judge(s, c, ToCv(q.R1), ToCv(q.P1), ToCv(q.R2), ToCv(q.P2));
      const VerticalDisparity vc = Judge(s, c, theirs.R1, theirs.P1, theirs.R2, theirs.P2);
      const Parity p = Compare(ours, theirs);
      std::cout << std::setprecision(5) << "[opencv-doc judgement alpha " << alpha << "] vertical disparity: ours "
                << "per-pair mean RMS " << vo.mean_rms << ", RMS " << vo.rms << ", max " << vo.max << " px | OpenCV "
                << vc.mean_rms << ", " << vc.rms << ", " << vc.max << " px"
                << " | P1 P2 Q max relative diff " << p.projection << ", R max |diff| " << p.rotation << ", ROIs "
                << ours.roi1 << ours.roi2 << " vs " << theirs.roi1 << theirs.roi2 << "\n";
      // Same calibration, same rectification: the same judgement.
      EXPECT_NEAR(vo.mean_rms, vc.mean_rms, 1e-5);
      EXPECT_NEAR(vo.rms, vc.rms, 1e-5);
      EXPECT_NEAR(vo.max, vc.max, 1e-4);
      EXPECT_LT(vo.rms, 0.3);  // the issue measures 0.171-0.180 px for this calibration
      EXPECT_LT(p.rotation, 1e-12);
      // Here the lenses are strong enough (k1 ~ -0.3 at the corners) that OpenCV's 5 fixed-point undistortion
      // iterations inside cv::stereoRectify stop ~0.005 px short; we invert the lens to convergence. That
      // moves the principal points and zoom by ~1e-5 relative, and ROI edges by at most one pixel.
      EXPECT_LT(p.projection, 1e-4);
      // ... and that shortfall is the size of the principal points' difference: OpenCV centres each view on
      // the mean of its 4 undistorted image corners.
      const std::vector<cv::Point2d> corners = {{0, 0}, {639, 0}, {0, 479}, {639, 479}};
      std::vector<cv::Point2d> five, converged;
      cv::undistortPoints(corners, five, c.K1, c.D1, theirs.R1, theirs.P1);
      cv::undistortPoints(corners, converged, c.K1, c.D1, theirs.R1, theirs.P1,
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14));
      double shortfall = 0;
      for (std::size_t i = 0; i < corners.size(); ++i)
        shortfall = std::max(shortfall, cv::norm(five[i] - converged[i]));
      const double dc = std::max(std::abs(q.P1(0, 2) - theirs.P1.at<double>(0, 2)),
                                 std::abs(q.P1(1, 2) - theirs.P1.at<double>(1, 2)));
      std::cout << "    OpenCV's 5-iteration undistortion at the left image corners is off by up to " << shortfall
                << " px; principal points differ by " << dc << " px\n";
      EXPECT_LT(dc, 2 * shortfall + 1e-5);
      for (const auto& pair :
           {std::make_pair(ours.roi1, FromCv(theirs.roi1)), std::make_pair(ours.roi2, FromCv(theirs.roi2))}) {
        EXPECT_LE(std::abs(pair.first.x - pair.second.x), 1);
        EXPECT_LE(std::abs(pair.first.y - pair.second.y), 1);
        EXPECT_LE(std::abs(pair.first.width - pair.second.width), 1);
        EXPECT_LE(std::abs(pair.first.height - pair.second.height), 1);
      }
    }
  }
}

// ---- Hartley's uncalibrated rectification ----------------------------------------------------------------

double RectifiedRowRms(const Eigen::Matrix3d& H1, const Eigen::Matrix3d& H2, const std::vector<cv::Point2f>& a,
                       const std::vector<cv::Point2f>& b) {
  double sum2 = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d p = H1 * Eigen::Vector3d(a[i].x, a[i].y, 1.0);
    const Eigen::Vector3d q = H2 * Eigen::Vector3d(b[i].x, b[i].y, 1.0);
    const double dy = p.y() / p.z() - q.y() / q.z();
    sum2 += dy * dy;
  }
  return std::sqrt(sum2 / a.size());
}

std::vector<double> Flatten(const std::vector<cv::Point2f>& pts) {
  std::vector<double> out;
  for (const cv::Point2f& p : pts) out.insert(out.end(), {double(p.x), double(p.y)});
  return out;
}

// H up to scale and sign: divided by its entry of largest magnitude.
Eigen::Matrix3d Normalized(const Eigen::Matrix3d& H) {
  Eigen::Index r, c;
  H.cwiseAbs().maxCoeff(&r, &c);
  return H / H(r, c);
}

TEST(StereoRectifyUncalibrated, OpenCVDocPairsBelowHalfPixel) {
  const DocSet& s = OpenCVDocSet();
  std::vector<cv::Point2f> a, b;
  for (std::size_t i = 0; i < s.left(5).size(); ++i) {
    a.insert(a.end(), s.left(5)[i].begin(), s.left(5)[i].end());
    b.insert(b.end(), s.right(5)[i].begin(), s.right(5)[i].end());
  }
  const cv::Mat Fcv = cv::findFundamentalMat(a, b, cv::FM_8POINT);
  ASSERT_EQ(Fcv.rows, 3);
  const Eigen::Matrix3d F = ToEigen(Fcv);
  const std::vector<double> pa = Flatten(a), pb = Flatten(b);
  const UncalibratedRectification ours = StereoRectifyUncalibrated(pa.data(), pb.data(), a.size(), F, 640, 480);
  cv::Mat H1cv, H2cv;
  ASSERT_TRUE(cv::stereoRectifyUncalibrated(a, b, Fcv, s.size, H1cv, H2cv));
  const double rms_ours = RectifiedRowRms(ours.H1, ours.H2, a, b);
  const double rms_cv = RectifiedRowRms(ToEigen(H1cv), ToEigen(H2cv), a, b);
  const double h_diff = std::max(RelativeError(Normalized(ours.H1), Normalized(ToEigen(H1cv))),
                                 RelativeError(Normalized(ours.H2), Normalized(ToEigen(H2cv))));
  std::cout << std::setprecision(5) << "[Hartley on opencv-doc corners, " << a.size() << " matches, "
            << ours.num_inliers << " inliers] vertical disparity RMS ours " << rms_ours << " px, OpenCV " << rms_cv
            << " px; H1 H2 max relative diff " << h_diff << "\n";
  EXPECT_LT(rms_ours, 0.5);
  EXPECT_NEAR(rms_ours, rms_cv, 1e-6);
  EXPECT_LT(h_diff, 1e-6);
}

TEST(StereoRectifyUncalibrated, ExactOnSyntheticMatches) {
  // Pinhole rig, F from its K, R, T: rectified rows agree to rounding; an outlier is rejected.
  Eigen::Matrix3d K;
  K << 520, 0, 315, 0, 518, 245, 0, 0, 1;
  const Eigen::Matrix3d R = EulerToMatrix(0.02, -0.04, 0.01);
  const Eigen::Vector3d T(-0.11, 0.01, 0.005);
  Eigen::Matrix3d Tx;
  Tx << 0, -T.z(), T.y(), T.z(), 0, -T.x(), -T.y(), T.x(), 0;
  const Eigen::Matrix3d F = K.inverse().transpose() * Tx * R * K.inverse();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> pa, pb;
  std::vector<cv::Point2f> unused;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d X(uni(rng), 0.7 * uni(rng), 3.0 + uni(rng));
    const Eigen::Vector2d a = (K * X).hnormalized(), b = (K * (R * X + T)).hnormalized();
    pa.insert(pa.end(), {a.x(), a.y()});
    pb.insert(pb.end(), {b.x(), b.y()});
  }
  pb[1] += 40;  // match 0 is an outlier
  const UncalibratedRectification h = StereoRectifyUncalibrated(pa.data(), pb.data(), 200, F, 640, 480);
  EXPECT_EQ(h.inliers[0], 0);
  EXPECT_EQ(h.num_inliers, 199u);
  double worst = 0;
  for (int i = 1; i < 200; ++i) {
    const Eigen::Vector2d p = (h.H1 * Eigen::Vector3d(pa[2 * i], pa[2 * i + 1], 1)).hnormalized();
    const Eigen::Vector2d q = (h.H2 * Eigen::Vector3d(pb[2 * i], pb[2 * i + 1], 1)).hnormalized();
    worst = std::max(worst, std::abs(p.y() - q.y()));
  }
  EXPECT_LT(worst, 1e-8);
}

// ---- bad input ---------------------------------------------------------------------------------------------

TEST(StereoRectify, RejectsBadInput) {
  const RigCamera l = MakeCamera(ModelId::kPlumbBob, 536, 536, 342, 236, {-0.2, 0.05, 0, 0, 0}, 640, 480);
  const RigCamera r = MakeCamera(ModelId::kPlumbBob, 530, 530, 330, 245, {-0.2, 0.04, 0, 0, 0}, 640, 480);
  const Rigid3d good(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1, 0, 0));
  EXPECT_NO_THROW(StereoRectify(l.cam, r.cam, good));
  EXPECT_THROW(StereoRectify(l.cam, r.cam, Rigid3d(1.1 * Eigen::Matrix3d::Identity(), good.t)), InvalidArgument);
  EXPECT_THROW(StereoRectify(l.cam, r.cam, Rigid3d(-Eigen::Matrix3d::Identity(), good.t)), InvalidArgument);
  EXPECT_THROW(StereoRectify(l.cam, r.cam, Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())),
               InvalidArgument);
  EXPECT_THROW(StereoRectify(l.cam, r.cam, Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(NAN, 0, 0))),
               InvalidArgument);
  const RigCamera small = MakeCamera(ModelId::kPlumbBob, 530, 530, 330, 245, {}, 320, 240);
  EXPECT_THROW(StereoRectify(l.cam, small.cam, good), InvalidArgument);
  StereoRectifyOptions o;
  o.image_width = 800;
  o.image_height = 600;
  EXPECT_THROW(StereoRectify(l.cam, r.cam, good, o), InvalidArgument);
  EXPECT_THROW(StereoRectify(CameraModel(), CameraModel(), good), InvalidArgument);  // no size at all
  for (double alpha : {-0.5, 1.5, double(NAN)}) {
    StereoRectifyOptions a;
    a.alpha = alpha;
    EXPECT_THROW(StereoRectify(l.cam, r.cam, good, a), InvalidArgument) << alpha;
  }
  StereoRectifyOptions n;
  n.new_width = 100;  // height missing
  EXPECT_THROW(StereoRectify(l.cam, r.cam, good, n), InvalidArgument);
  const StereoRectifyResult rect = StereoRectify(l.cam, r.cam, good);
  cv::Mat mx, my;
  EXPECT_THROW(StereoRectifyMaps(l.cam, rect, 2, &mx, &my), InvalidArgument);
}

TEST(StereoRectify, ExplicitImageSizeForSizelessCameras) {
  const RigCamera l = MakeCamera(ModelId::kPlumbBob, 536, 536, 342, 236, {-0.2, 0.05, 0, 0, 0}, 640, 480);
  const RigCamera r = MakeCamera(ModelId::kPlumbBob, 530, 530, 330, 245, {-0.2, 0.04, 0, 0, 0}, 640, 480);
  const CameraModel l0 = CameraModel::FromK(ModelId::kPlumbBob, l.cam.K(), l.cam.dist(), 0, 0);
  const CameraModel r0 = CameraModel::FromK(ModelId::kPlumbBob, r.cam.K(), r.cam.dist(), 0, 0);
  const Rigid3d rl(EulerToMatrix(0.01, 0.02, -0.01), Eigen::Vector3d(-0.1, 0.001, 0.002));
  StereoRectifyOptions o;
  o.alpha = 0.5;
  o.image_width = 640;
  o.image_height = 480;
  const StereoRectifyResult sized = StereoRectify(l.cam, r.cam, rl, o);
  const StereoRectifyResult sizeless = StereoRectify(l0, r0, rl, o);
  EXPECT_EQ(sized.rectification, sizeless.rectification);
  EXPECT_EQ(sized.roi1, sizeless.roi1);
  EXPECT_EQ(sized.width, 640);
  EXPECT_THROW(StereoRectify(l0, r0, rl), InvalidArgument);  // no size anywhere
}

TEST(StereoRectifyUncalibrated, RejectsBadInput) {
  Eigen::Matrix3d F;
  F << 0, -0.001, 0.1, 0.001, 0, -0.3, -0.1, 0.3, 0;  // [t]x-like, rank 2: epipoles at infinity-ish
  std::vector<double> pa, pb;
  for (int i = 0; i < 20; ++i) {
    pa.insert(pa.end(), {10.0 * i, 5.0 * i});  // all on one line
    pb.insert(pb.end(), {10.0 * i + 3, 5.0 * i});
  }
  // Too few matches.
  EXPECT_THROW(StereoRectifyUncalibrated(pa.data(), pb.data(), 5, F, 640, 480, 0), CalibrationError);
  // Collinear matches.
  EXPECT_THROW(StereoRectifyUncalibrated(pa.data(), pb.data(), 20, F, 640, 480, 0), CalibrationError);
  // Rank-1 F, non-finite F, bad size.
  const Eigen::Matrix3d rank1 = Eigen::Vector3d(1, 2, 3) * Eigen::RowVector3d(0.1, 0.2, 0.3);
  EXPECT_THROW(StereoRectifyUncalibrated(pa.data(), pb.data(), 20, rank1, 640, 480), InvalidArgument);
  Eigen::Matrix3d bad = F;
  bad(0, 0) = NAN;
  EXPECT_THROW(StereoRectifyUncalibrated(pa.data(), pb.data(), 20, bad, 640, 480), InvalidArgument);
  EXPECT_THROW(StereoRectifyUncalibrated(pa.data(), pb.data(), 20, F, 0, 480), InvalidArgument);
  pa[3] = INFINITY;
  EXPECT_THROW(StereoRectifyUncalibrated(pa.data(), pb.data(), 20, F, 640, 480), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
