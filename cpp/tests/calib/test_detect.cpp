// Targets and corner detection. Ground truth comes from OpenCV (cv::calibrateCamera on our corners,
// cv::aruco::CharucoBoard::draw for ChArUco images) or from boards rendered here with known corners.
#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "stereorig/calib/detect.h"
#include "stereorig/calib/target.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

// ---- helpers ---------------------------------------------------------------------------------------------

std::vector<cv::Mat> LoadSet(const std::string& set, int flags) {
  std::vector<cv::Mat> images;
  for (int k = 1; k <= 14; ++k) {
    if (k == 10) continue;  // opencv-doc ships no left10 / right10
    char name[32];
    std::snprintf(name, sizeof name, "/%s%02d.jpg", set.c_str(), k);
    images.push_back(cv::imread(std::string(STEREORIG_OPENCV_DATA) + name, flags));
    EXPECT_FALSE(images.back().empty()) << name;
  }
  return images;
}

std::vector<cv::Point2f> ToCv(const std::vector<Eigen::Vector2d>& p) {
  std::vector<cv::Point2f> out;
  for (const auto& q : p) out.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  return out;
}

std::vector<cv::Point3f> ToCv(const std::vector<Eigen::Vector3d>& p) {
  std::vector<cv::Point3f> out;
  for (const auto& q : p) out.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.f);
  return out;
}

struct CvCalibration {
  double rms = 0;
  std::vector<double> per_view;
  std::vector<cv::Mat> rvecs, tvecs;
};

// cv::calibrateCamera with default flags (plumb_bob) on detections; per-view RMS as OpenCV's sample computes it.
CvCalibration CalibrateWithOpenCv(const std::vector<Detection>& detections, const Target& target, cv::Size size) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& d : detections) {
    obj.push_back(ToCv(target.ObjectPoints(d.ids)));
    img.push_back(ToCv(d.points));
  }
  CvCalibration out;
  cv::Mat K, dist;
  out.rms = cv::calibrateCamera(obj, img, size, K, dist, out.rvecs, out.tvecs);
  for (size_t v = 0; v < obj.size(); ++v) {
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj[v], out.rvecs[v], out.tvecs[v], K, dist, proj);
    out.per_view.push_back(cv::norm(img[v], proj, cv::NORM_L2) / std::sqrt(static_cast<double>(proj.size())));
  }
  return out;
}

// A chessboard rendered through the homography H (board square units -> pixels): squares of side 1 with the
// board spanning [0, cols + 1] x [0, rows + 1], square (0, 0) dark, white surround; inner corner (c, r) at
// board point (c + 1, r + 1). Anti-aliased by 288 point samples per pixel: a 144-point Fibonacci lattice and its
// point reflection. A regular s x s grid would quantise axis-aligned edges to 1/(2s) px and, for odd s, put
// samples on edges through pixel centres; this set is point-symmetric and has 288 distinct x and y offsets.
// Then a Gaussian blur (float, 0..255).
//
// Most pixels lie inside one square (or wholly off the board), where all 288 samples agree; those are found
// exactly and cheaply, so the sampling runs only along edges (under the sanitizers a full render took a minute):
// the homography maps the pixel square to a convex quadrilateral, and when its four corners lie in the same
// (convex) square, so does every sample. Off the board, which is not convex, the same holds away from the
// board's four corners. The image is the same, bit for bit, as sampling every pixel.
cv::Mat RenderClean(cv::Size size, const Eigen::Matrix3d& H, int cols, int rows, double blur) {
  const Eigen::Matrix3d Hinv = H.inverse();
  constexpr int kN = 144, kA = 89;
  std::vector<Eigen::Vector2d> offsets;
  for (int k = 0; k < kN; ++k) {
    const Eigen::Vector2d o((k + 0.5) / kN - 0.5, ((kA * k) % kN + 0.5) / kN - 0.5);
    offsets.push_back(o);
    offsets.push_back(-o);
  }
  const double dark = 40, bright = 210;
  // The square a board point is in (row-major over the (cols + 1) x (rows + 1) squares), -1 off the board.
  auto square = [&](const Eigen::Vector3d& image_point) {
    const Eigen::Vector2d b = (Hinv * image_point).hnormalized();
    const bool on = b.x() >= 0 && b.y() >= 0 && b.x() < cols + 1 && b.y() < rows + 1;
    return on ? static_cast<int>(std::floor(b.y())) * (cols + 1) + static_cast<int>(std::floor(b.x())) : -1;
  };
  auto value = [&](int sq) { return sq >= 0 && (sq / (cols + 1) + sq % (cols + 1)) % 2 == 0 ? dark : bright; };
  std::vector<Eigen::Vector2d> board_corners;
  for (const auto& c : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(cols + 1, 0, 1), Eigen::Vector3d(0, rows + 1, 1),
                        Eigen::Vector3d(cols + 1, rows + 1, 1)})
    board_corners.push_back((H * c).hnormalized());
  cv::Mat img(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      int corner_square[4];
      bool in_front = true;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p(x + (k % 2 ? 0.5 : -0.5), y + (k / 2 ? 0.5 : -0.5), 1.0);
        in_front = in_front && Hinv.row(2).dot(p) > 0;
        corner_square[k] = square(p);
      }
      bool uniform =
          in_front && std::all_of(corner_square + 1, corner_square + 4, [&](int sq) { return sq == corner_square[0]; });
      if (uniform && corner_square[0] < 0)
        for (const auto& c : board_corners) uniform = uniform && (std::abs(c.x() - x) > 3 || std::abs(c.y() - y) > 3);
      if (uniform) {
        img.at<float>(y, x) = static_cast<float>(value(corner_square[0]));
        continue;
      }
      double sum = 0;
      // Board coordinates are affine in the pixel offset only approximately; map every sample exactly.
      for (const auto& o : offsets) sum += value(square(Eigen::Vector3d(x + o.x(), y + o.y(), 1.0)));
      img.at<float>(y, x) = static_cast<float>(sum / offsets.size());
    }
  if (blur > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur);
  return img;
}

// Adds Gaussian noise (grey levels) and quantises to 8 bits.
cv::Mat AddNoise(const cv::Mat& clean, double noise, unsigned seed) {
  cv::Mat img = clean.clone();
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, static_cast<float>(noise));
  if (noise > 0)
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) img.at<float>(y, x) += n(rng);
  cv::Mat out;
  img.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

cv::Mat RenderChessboard(cv::Size size, const Eigen::Matrix3d& H, int cols, int rows, double blur, double noise,
                         unsigned seed) {
  return AddNoise(RenderClean(size, H, cols, rows, blur), noise, seed);
}

// A board homography: square units -> pixels, tilted by the given angles (radians) around the board centre.
Eigen::Matrix3d BoardHomography(int cols, int rows, double square_px, double tilt_x, double tilt_y, double roll,
                                cv::Size size) {
  const double f = 800;
  // A principal point off the pixel grid keeps the corners of the frontal pose off integer positions.
  const Eigen::Matrix3d K =
      (Eigen::Matrix3d() << f, 0, size.width / 2.0 + 0.37, 0, f, size.height / 2.0 + 0.21, 0, 0, 1).finished();
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const double z = f / square_px;  // distance at which one square unit spans square_px pixels
  const Eigen::Vector3d centre((cols + 1) / 2.0, (rows + 1) / 2.0, 0.0);
  const Eigen::Vector3d t = Eigen::Vector3d(0, 0, z) - R * centre;
  Eigen::Matrix3d M;
  M.col(0) = R.col(0);
  M.col(1) = R.col(1);
  M.col(2) = t;
  return K * M;
}

Eigen::Vector2d TrueCorner(const Eigen::Matrix3d& H, int c, int r) {
  return (H * Eigen::Vector3d(c + 1.0, r + 1.0, 1.0)).hnormalized();
}

// ---- targets ---------------------------------------------------------------------------------------------

TEST(Target, ChessboardObjectPointsAreRowMajorAlongCols) {
  const Target t = Target::Chessboard(9, 6, 0.025);
  const auto pts = t.ObjectPoints();
  ASSERT_EQ(pts.size(), 54u);
  EXPECT_TRUE(pts[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_NEAR((pts[1] - Eigen::Vector3d(0.025, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((pts[9] - Eigen::Vector3d(0, 0.025, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((pts[53] - Eigen::Vector3d(8 * 0.025, 5 * 0.025, 0)).norm(), 0, 1e-15);
  const auto some = t.ObjectPoints({10, 53});
  EXPECT_NEAR((some[0] - pts[10]).norm(), 0, 1e-15);
  EXPECT_NEAR((some[1] - pts[53]).norm(), 0, 1e-15);
}

TEST(Target, CharucoGridIsSquaresMinusOne) {
  const Target t = Target::Charuco(7, 5, 0.04, 0.03, "DICT_4X4_50");
  EXPECT_EQ(t.GridCols(), 6);
  EXPECT_EQ(t.GridRows(), 4);
  EXPECT_EQ(t.ObjectPoints().size(), 24u);
}

TEST(Target, BadFieldsThrowInvalidArgument) {
  EXPECT_THROW(Target::Chessboard(1, 6, 0.025), InvalidArgument);
  EXPECT_THROW(Target::Chessboard(9, 6, 0.0), InvalidArgument);
  EXPECT_THROW(Target::Chessboard(9, 6, NAN), InvalidArgument);
  EXPECT_THROW(Target::Charuco(7, 5, 0.04, 0.05, "DICT_4X4_50"), InvalidArgument);    // marker > square
  EXPECT_THROW(Target::Charuco(7, 5, 0.04, 0.03, "DICT_9X9_7"), InvalidArgument);     // unknown dictionary
  EXPECT_THROW(Target::Charuco(12, 12, 0.04, 0.03, "DICT_4X4_50"), InvalidArgument);  // 72 markers > 50
  EXPECT_THROW(Target::Charuco(2, 5, 0.04, 0.03, "DICT_4X4_50"), InvalidArgument);
  EXPECT_THROW(Target::Chessboard(9, 6, 0.025).ObjectPoints({54}), InvalidArgument);
  Target bad;  // default: zero sizes
  const cv::Mat image(100, 100, CV_8U, cv::Scalar(128));
  EXPECT_THROW(Detect(image, bad), InvalidArgument);
  EXPECT_THROW(DetectMany({image}, bad), InvalidArgument);
  try {
    Target::Chessboard(9, 6, -1);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("square"), std::string::npos) << e.what();
  }
}

// ---- real images: OpenCV's sample stereo set -------------------------------------------------------------

TEST(DetectChessboard, FindsAllThirteenViewsOfBothSets) {
  const Target target = Target::Chessboard(9, 6, 0.025);
  for (const std::string set : {"left", "right"}) {
    const auto dets = DetectMany(LoadSet(set, cv::IMREAD_COLOR), target, {}, 2);
    ASSERT_EQ(dets.size(), 13u);
    std::vector<int> all(54);
    std::iota(all.begin(), all.end(), 0);
    for (const auto& d : dets) {
      EXPECT_TRUE(d.found) << set << ": " << d.message;
      EXPECT_EQ(d.ids, all);
      EXPECT_EQ(d.points.size(), 54u);
      // Corners predicted from their neighbours (cubic in the grid) agree to corner noise (0.06-0.12 px here).
      EXPECT_LT(d.grid_residual, 0.2) << set;
    }
  }
}

// The accuracy the issue asks of the whole pipeline, measured with OpenCV's own solver on our corners
// (all corners, none rejected): cornerSubPix (7,7) gives 0.183 / 0.188 px here, (11,11) 0.408 px.
TEST(DetectChessboard, CornersBeatCornerSubPixThroughCvCalibrateCamera) {
  const Target target = Target::Chessboard(9, 6, 0.025);
  const double max_rms[] = {0.17, 0.175};
  int k = 0;
  for (const std::string set : {"left", "right"}) {
    const auto images = LoadSet(set, cv::IMREAD_GRAYSCALE);
    const auto dets = DetectMany(images, target);
    for (const auto& d : dets) ASSERT_TRUE(d.found) << d.message;
    const CvCalibration cal = CalibrateWithOpenCv(dets, target, images[0].size());
    EXPECT_LE(cal.rms, max_rms[k++]) << set;
    for (size_t v = 0; v < cal.per_view.size(); ++v) EXPECT_LE(cal.per_view[v], 0.25) << set << " view " << v;
  }
}

// Ids must name the same physical corner in every view and in both cameras: the rotation from the left to
// the right camera, computed per pair from each camera's own calibration, is the same rig for all 13 pairs.
// One view numbered from the other end would turn its board 180 degrees and break the agreement.
TEST(DetectChessboard, IdsAgreeAcrossViewsAndBetweenStereoCameras) {
  const Target target = Target::Chessboard(9, 6, 0.025);
  const auto left_images = LoadSet("left", cv::IMREAD_GRAYSCALE);
  const auto right_images = LoadSet("right", cv::IMREAD_GRAYSCALE);
  const CvCalibration left = CalibrateWithOpenCv(DetectMany(left_images, target), target, left_images[0].size());
  const CvCalibration right = CalibrateWithOpenCv(DetectMany(right_images, target), target, right_images[0].size());
  std::vector<cv::Mat> right_from_left;
  for (size_t v = 0; v < left.rvecs.size(); ++v) {
    cv::Mat Rl, Rr;
    cv::Rodrigues(left.rvecs[v], Rl);
    cv::Rodrigues(right.rvecs[v], Rr);
    right_from_left.push_back(Rr * Rl.t());
  }
  for (size_t v = 0; v < right_from_left.size(); ++v) {
    cv::Mat diff = right_from_left[v] * right_from_left[0].t(), rvec;
    cv::Rodrigues(diff, rvec);
    EXPECT_LT(cv::norm(rvec) * 180 / CV_PI, 3.0) << "pair " << v;
  }
}

TEST(DetectChessboard, DetectManyInParallelEqualsOneByOne) {
  const Target target = Target::Chessboard(9, 6, 0.025);
  const auto images = LoadSet("right", cv::IMREAD_GRAYSCALE);
  const auto many = DetectMany(images, target, {}, 3);
  for (size_t k = 0; k < images.size(); ++k) {
    const Detection one = Detect(images[k], target);
    ASSERT_EQ(one.found, many[k].found);
    ASSERT_EQ(one.points.size(), many[k].points.size());
    for (size_t i = 0; i < one.points.size(); ++i) EXPECT_EQ(one.points[i], many[k].points[i]);
    EXPECT_EQ(one.method, many[k].method);
  }
  EXPECT_THROW(DetectMany(images, target, {}, -1), InvalidArgument);
}

// ---- no board, bad images ----------------------------------------------------------------------------------

TEST(DetectChessboard, ImageWithoutBoardIsNotFoundAndNotFatal) {
  const Target target = Target::Chessboard(9, 6, 0.025);
  cv::Mat noise(480, 640, CV_8U);
  cv::randu(noise, 0, 255);
  const cv::Mat flat(480, 640, CV_8U, cv::Scalar(90));
  const Detection d = Detect(noise, target);
  EXPECT_FALSE(d.found);
  EXPECT_FALSE(d.message.empty());
  // A real image of another board size is not a 9x6 board either.
  const cv::Mat left01 = cv::imread(std::string(STEREORIG_OPENCV_DATA) + "/left01.jpg", cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(Detect(left01, Target::Chessboard(10, 7, 0.025)).found);
  const auto many = DetectMany({noise, left01, flat, cv::Mat(), left01}, target, {}, 2);
  ASSERT_EQ(many.size(), 5u);
  EXPECT_FALSE(many[0].found);
  EXPECT_TRUE(many[1].found);
  EXPECT_FALSE(many[2].found);
  EXPECT_FALSE(many[3].found);  // an empty image: listed, not thrown
  EXPECT_NE(many[3].message.find("image"), std::string::npos) << many[3].message;
  EXPECT_TRUE(many[4].found);
  EXPECT_THROW(Detect(cv::Mat(), target), InvalidArgument);
}

TEST(DetectChessboard, SixteenBitAndColourGiveTheSameCorners) {
  const Target target = Target::Chessboard(9, 6, 0.025);
  const cv::Mat grey = cv::imread(std::string(STEREORIG_OPENCV_DATA) + "/left03.jpg", cv::IMREAD_GRAYSCALE);
  cv::Mat grey16, rgb;
  grey.convertTo(grey16, CV_16U, 16.0);  // a 12-bit sensor's range
  cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
  const Detection a = Detect(grey, target), b = Detect(grey16, target), c = Detect(rgb, target);
  ASSERT_TRUE(a.found && b.found && c.found);
  for (size_t k = 0; k < a.points.size(); ++k) {
    EXPECT_LT((a.points[k] - b.points[k]).norm(), 0.01);
    EXPECT_LT((a.points[k] - c.points[k]).norm(), 0.01);
  }
}

// ---- synthetic boards: refiner accuracy and bias against known corners ---------------------------------------

struct RefinerStats {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double rms = 0, max = 0, sigma_reported = 0;
  int n = 0;
};

// Detect() on rendered boards; errors against the true corners over several poses and noise seeds.
RefinerStats MeasureRendered(double blur, double noise, int seeds) {
  const cv::Size size(640, 480);
  const int cols = 9, rows = 6;
  const Target target = Target::Chessboard(cols, rows, 0.025);
  RefinerStats st;
  std::vector<Eigen::Vector2d> errors;
  // Square size (px), tilts and roll (rad); every pose is rolled so no edge is parallel to the pixel grid.
  const double poses[][4] = {{38, 0.05, 0.0, 0.13}, {30, 0.5, -0.3, 0.2}, {28, -0.6, 0.4, -0.4}, {45, 0.3, 0.6, 1.0}};
  for (const auto& pose : poses) {
    const Eigen::Matrix3d H = BoardHomography(cols, rows, pose[0], pose[1], pose[2], pose[3], size);
    const cv::Mat clean = RenderClean(size, H, cols, rows, blur);
    for (int seed = 0; seed < seeds; ++seed) {
      const cv::Mat img = AddNoise(clean, noise, 17u * seed + 3u);
      const Detection d = Detect(img, target);
      EXPECT_TRUE(d.found) << d.message;
      if (!d.found) continue;
      for (size_t k = 0; k < d.points.size(); ++k) {
        const Eigen::Vector2d e = d.points[k] - TrueCorner(H, d.ids[k] % cols, d.ids[k] / cols);
        errors.push_back(e);
        st.max = std::max(st.max, e.norm());
        st.sigma_reported += d.sigma[k] * d.sigma[k];
      }
    }
  }
  st.n = static_cast<int>(errors.size());
  for (const auto& e : errors) st.mean += e / st.n;
  for (const auto& e : errors) st.rms += e.squaredNorm() / st.n;
  st.rms = std::sqrt(st.rms / 2);  // per coordinate
  st.sigma_reported = std::sqrt(st.sigma_reported / st.n);
  return st;
}

TEST(RefineCorners, RenderedBoardsAreAccurateAndUnbiased) {
  const RefinerStats clean = MeasureRendered(0.7, 0.0, 1);
  EXPECT_LT(clean.rms, 0.02);
  EXPECT_LT(clean.mean.norm(), 0.01);
  const RefinerStats noisy = MeasureRendered(1.0, 4.0, 4);  // contrast 170 grey levels, noise sigma 4
  std::printf(
      "rendered boards: clean rms %.4f px (mean %.4f, %.4f); noisy rms %.4f px, max %.4f, mean (%.4f, "
      "%.4f), reported sigma %.4f\n",
      clean.rms, clean.mean.x(), clean.mean.y(), noisy.rms, noisy.max, noisy.mean.x(), noisy.mean.y(),
      noisy.sigma_reported);
  EXPECT_LT(noisy.rms, 0.05);
  EXPECT_LT(noisy.mean.norm(), 3 * noisy.rms / std::sqrt(noisy.n) + 0.005);
  // The refiner's own sigma is an honest order of magnitude of the true error.
  EXPECT_GT(noisy.sigma_reported, 0.5 * noisy.rms);
  EXPECT_LT(noisy.sigma_reported, 2.0 * noisy.rms);
}

TEST(RefineCorners, BadArgumentsThrow) {
  const cv::Mat image(100, 100, CV_8U, cv::Scalar(128));
  std::vector<Eigen::Vector2d> points{{50, 50}};
  EXPECT_THROW(RefineCorners(image, points, {}), InvalidArgument);
  EXPECT_THROW(RefineCorners(image, points, {0.0}), InvalidArgument);
  EXPECT_THROW(RefineCorners(cv::Mat(), points, {5.0}), InvalidArgument);
  // A flat image has no corner: the point stays where it was, with an unknown sigma.
  const auto sigma = RefineCorners(image, points, {5.0});
  EXPECT_EQ(points[0], Eigen::Vector2d(50, 50));
  EXPECT_TRUE(std::isnan(sigma[0]));
}

// A frontal, axis-aligned board rendered exactly: the checker is s(u) s(v) with s a +-1 square wave, so a
// pixel's box average is the product of two 1-D integrals. Corners at sub-pixel phase (t, t).
cv::Mat RenderFrontalExact(double t, double square, double blur) {
  const double origin = 50 + t;
  auto box = [&](double x) {  // integral of s over the pixel [x - 0.5, x + 0.5]
    double acc = 0, a = x - 0.5 - origin;
    const double hi = x + 0.5 - origin;
    while (a < hi - 1e-12) {
      const double next = std::min(hi, (std::floor(a / square + 1e-12) + 1) * square);
      const long k = static_cast<long>(std::floor((a + next) / (2 * square)));
      acc += (k % 2 == 0 ? 1.0 : -1.0) * (next - a);
      a = next;
    }
    return acc;
  };
  cv::Mat img(300, 300, CV_32F);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<float>(y, x) = static_cast<float>(125 - 85 * box(x) * box(y));
  if (blur > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur);
  return img;  // float: no quantisation, so only the refiner's own phase dependence remains
}

// Pixel locking: the error that depends on where the corner falls inside its pixel (interpolating a sampled
// edge). Phases 0 and 0.5 are exact by symmetry; elsewhere ours stays well below cornerSubPix's.
TEST(RefineCorners, PixelLockingIsSmallerThanCornerSubPix) {
  const double square = 40;
  for (double blur : {0.7, 1.2}) {
    double ours_max = 0, theirs_max = 0;
    for (double t : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7}) {
      const cv::Mat img = RenderFrontalExact(t, square, blur);
      std::vector<Eigen::Vector2d> truth, refined;
      for (int r = 1; r <= 4; ++r)
        for (int c = 1; c <= 4; ++c) {
          truth.emplace_back(50 + t + c * square, 50 + t + r * square);
          refined.push_back(truth.back() + Eigen::Vector2d(0.6, -0.4));
        }
      std::vector<cv::Point2f> cv_pts = ToCv(refined);
      RefineCorners(img, refined, std::vector<double>(refined.size(), 0.7 * square));
      cv::cornerSubPix(img, cv_pts, cv::Size(12, 12), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-5));
      double ours = 0, theirs = 0;
      for (size_t k = 0; k < truth.size(); ++k) {
        ours = std::max(ours, (refined[k] - truth[k]).norm());
        theirs = std::max(theirs, (Eigen::Vector2d(cv_pts[k].x, cv_pts[k].y) - truth[k]).norm());
      }
      if (t == 0.0 || t == 0.5) EXPECT_LT(ours, 1e-3) << "phase " << t;
      ours_max = std::max(ours_max, ours);
      theirs_max = std::max(theirs_max, theirs);
    }
    std::printf("pixel locking, blur %.1f px: ours %.4f px, cornerSubPix(12,12) %.4f px\n", blur, ours_max, theirs_max);
    EXPECT_LT(ours_max, 0.03) << "blur " << blur;
    EXPECT_LT(ours_max, 0.6 * theirs_max) << "blur " << blur;
  }
}

// Our refiner against cv::cornerSubPix with the same adaptive window and start, on known corners.
TEST(RefineCorners, MoreAccurateThanCornerSubPixOnRenderedBoards) {
  const cv::Size size(640, 480);
  const int cols = 9, rows = 6;
  double ours = 0, theirs = 0;
  int n = 0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  const Eigen::Matrix3d H = BoardHomography(cols, rows, 30, 0.6, -0.4, 0.3, size);
  const cv::Mat clean = RenderClean(size, H, cols, rows, 1.0);
  for (int seed = 0; seed < 3; ++seed) {
    const cv::Mat img = AddNoise(clean, 4.0, 100u + seed);
    std::vector<Eigen::Vector2d> truth, start;
    std::vector<double> radius;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        truth.push_back(TrueCorner(H, c, r));
        start.push_back(truth.back() + Eigen::Vector2d(jitter(rng), jitter(rng)));
        double nearest = 1e9;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc)
            if (dr || dc) nearest = std::min(nearest, (TrueCorner(H, c + dc, r + dr) - truth.back()).norm());
        radius.push_back(0.7 * nearest);
      }
    std::vector<Eigen::Vector2d> refined = start;
    RefineCorners(img, refined, radius);
    std::vector<cv::Point2f> cv_pts = ToCv(start);
    for (size_t k = 0; k < cv_pts.size(); ++k) {
      std::vector<cv::Point2f> one{cv_pts[k]};
      const int w = static_cast<int>(std::lround(0.3 / 0.7 * radius[k]));  // cornerSubPix's best fraction here
      cv::cornerSubPix(img, one, cv::Size(w, w), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
      theirs += (Eigen::Vector2d(one[0].x, one[0].y) - truth[k]).squaredNorm();
      ours += (refined[k] - truth[k]).squaredNorm();
      ++n;
    }
  }
  ours = std::sqrt(ours / n);
  theirs = std::sqrt(theirs / n);
  std::printf("rendered, same starts: ours %.4f px, cornerSubPix %.4f px\n", ours, theirs);
  EXPECT_LT(ours, theirs);
}

// ---- canonical order on rendered boards --------------------------------------------------------------------

// Views of the board turned upside down: ids follow the board (colour parity), not the image.
TEST(DetectChessboard, OriginFollowsTheBoardWhenTurned) {
  const cv::Size size(640, 480);
  const Target target = Target::Chessboard(9, 6, 0.025);
  for (double roll : {0.0, 0.5, 2.0, M_PI, -2.5}) {
    const Eigen::Matrix3d H = BoardHomography(9, 6, 34, 0.3, -0.2, roll, size);
    const Detection d = Detect(RenderChessboard(size, H, 9, 6, 0.8, 2.0, 1), target);
    ASSERT_TRUE(d.found) << roll;
    for (size_t k = 0; k < d.points.size(); ++k)
      ASSERT_LT((d.points[k] - TrueCorner(H, d.ids[k] % 9, d.ids[k] / 9)).norm(), 0.2) << "roll " << roll;
  }
}

// cols + rows even: the board looks the same turned 180 degrees; the origin is chosen and the note says so.
TEST(DetectChessboard, SymmetricBoardAmbiguityIsReported) {
  const cv::Size size(640, 480);
  const Eigen::Matrix3d H = BoardHomography(8, 6, 36, 0.2, 0.3, 0.1, size);
  const Detection d = Detect(RenderChessboard(size, H, 8, 6, 0.8, 2.0, 1), Target::Chessboard(8, 6, 0.025));
  ASSERT_TRUE(d.found) << d.message;
  EXPECT_NE(d.message.find("symmetric"), std::string::npos) << d.message;
  // Corner 0 is the one nearest the image top-left.
  for (const auto& p : d.points) EXPECT_LE(d.points[0].sum(), p.sum() + 1e-9);
}

// ---- ChArUco -----------------------------------------------------------------------------------------------

struct CharucoScene {
  cv::Mat image;
  Eigen::Matrix3d H;  // drawn-board pixels -> image pixels
  double square_px;
  int margin;
};

// cv::aruco's own drawing of the board (sharp, square_px per square), warped by a mild perspective and area-
// averaged down by 2 so the edges are anti-aliased.
CharucoScene RenderCharuco(const Target& t, cv::Size out_size, const Eigen::Matrix3d& warp_half) {
  CharucoScene s;
  s.square_px = 80;
  s.margin = 40;
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const auto board = cv::aruco::CharucoBoard::create(t.squares_x, t.squares_y, static_cast<float>(t.square),
                                                     static_cast<float>(t.marker), dict);
  cv::Mat drawn;
  const int w = static_cast<int>(t.squares_x * s.square_px) + 2 * s.margin;
  const int h = static_cast<int>(t.squares_y * s.square_px) + 2 * s.margin;
  board->draw(cv::Size(w, h), drawn, s.margin, 1);
  // Full-resolution warp (drawn -> 2x output), then 2x2 area average: out = (big + 0.5) / 2 - 0.5.
  const Eigen::Matrix3d down = (Eigen::Matrix3d() << 0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1).finished();
  const Eigen::Matrix3d big = down.inverse() * warp_half;
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = big(r, c);
  cv::Mat warped;
  cv::warpPerspective(drawn, warped, Hcv, cv::Size(out_size.width * 2, out_size.height * 2), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::resize(warped, s.image, out_size, 0, 0, cv::INTER_AREA);
  s.H = warp_half;
  return s;
}

// The drawn board's inner corner (c, r): square edges fall between pixels, at integer - 0.5.
Eigen::Vector2d DrawnCorner(const CharucoScene& s, int c, int r) {
  return Eigen::Vector2d(s.margin + (c + 1) * s.square_px - 0.5, s.margin + (r + 1) * s.square_px - 0.5);
}

TEST(DetectCharuco, FullAndCroppedBoardsGiveCorrectIds) {
  const Target t = Target::Charuco(7, 5, 0.04, 0.03, "DICT_4X4_50");
  Eigen::Matrix3d warp;  // drawn pixels -> 800x600 image, mild perspective
  warp << 0.62, 0.08, 90, -0.05, 0.66, 80, 0.00012, -0.00008, 1;
  const CharucoScene scene = RenderCharuco(t, cv::Size(800, 600), warp);
  auto truth = [&](int id) {
    return (scene.H * DrawnCorner(scene, id % t.GridCols(), id / t.GridCols()).homogeneous()).hnormalized().eval();
  };
  const Detection full = Detect(scene.image, t);
  ASSERT_TRUE(full.found) << full.message;
  EXPECT_EQ(full.ids.size(), 24u) << full.message;
  double err2 = 0;
  for (size_t k = 0; k < full.ids.size(); ++k) {
    const double e = (full.points[k] - truth(full.ids[k])).norm();
    EXPECT_LT(e, 0.15) << "id " << full.ids[k];
    err2 += e * e;
  }
  std::printf("charuco full board: %zu corners, rms error %.4f px\n", full.ids.size(),
              std::sqrt(err2 / full.ids.size()));
  EXPECT_LT(std::sqrt(err2 / full.ids.size()), 0.05);

  // Cropped: the right part of the board is cut off by the image edge.
  const int crop_w = static_cast<int>(std::lround(truth(3).x() + 0.6 * (truth(4).x() - truth(3).x())));
  const cv::Mat cropped = scene.image(cv::Rect(0, 0, crop_w, scene.image.rows)).clone();
  const Detection part = Detect(cropped, t);
  ASSERT_TRUE(part.found) << part.message;
  EXPECT_LT(part.ids.size(), 24u);
  EXPECT_GE(part.ids.size(), 8u);
  double nearest_edge = 1e9;
  for (size_t k = 0; k < part.ids.size(); ++k) {
    EXPECT_LT((part.points[k] - truth(part.ids[k])).norm(), 0.15) << "id " << part.ids[k];
    nearest_edge = std::min(nearest_edge, crop_w - 1 - part.points[k].x());
  }
  // Partial boards let corners reach the image edge: some corner lies within a square of it.
  EXPECT_LT(nearest_edge, 0.6 * (truth(4).x() - truth(3).x()) + 1);
}

TEST(DetectCharuco, NoMarkersIsNotFound) {
  const Target t = Target::Charuco(7, 5, 0.04, 0.03, "DICT_4X4_50");
  const cv::Mat left01 = cv::imread(std::string(STEREORIG_OPENCV_DATA) + "/left01.jpg", cv::IMREAD_COLOR);
  const Detection d = Detect(left01, t);
  EXPECT_FALSE(d.found);
  EXPECT_FALSE(d.message.empty());
}

}  // namespace
}  // namespace stereorig
