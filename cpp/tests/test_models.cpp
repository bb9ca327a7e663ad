// CameraModel against OpenCV's own C++ implementation (cv::projectPoints, cv::fisheye::projectPoints,
// cv::undistortPoints) and against exact math: projection, unprojection, Jacobians, bad input and the
// lecture's pinhole exercise.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/models.h"
#include "stereorig/camera/ray.h"
#include "stereorig/camera/rigid3.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- the cameras under test ----------------------------------------------------------------------

struct TestCamera {
  std::string label;
  CameraModel cam;
  cv::Mat K;  // 3x3 CV_64F
  cv::Mat D;  // 1xN CV_64F (empty for pinhole)
};

TestCamera MakeTestCamera(const std::string& label, ModelId id, const cv::Mat& K, const std::vector<double>& dist,
                          int w, int h) {
  Eigen::Matrix3d Ke;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Ke(r, c) = K.at<double>(r, c);
  TestCamera t{label, CameraModel::FromK(id, Ke, dist, w, h), K.clone(), cv::Mat()};
  if (!dist.empty()) t.D = cv::Mat(dist, true).reshape(1, 1);
  return t;
}

// left_intrinsics.yml shipped with Debian's opencv-doc: a real 640x480 plumb_bob calibration.
void LoadLeftIntrinsics(cv::Mat* K, std::vector<double>* dist, cv::Size* size) {
  const std::string path = std::string(STEREORIG_OPENCV_DATA) + "/left_intrinsics.yml";
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened()) << path;
  cv::Mat D;
  fs["camera_matrix"] >> *K;
  fs["distortion_coefficients"] >> D;
  size->width = static_cast<int>(fs["image_width"]);
  size->height = static_cast<int>(fs["image_height"]);
  ASSERT_EQ(K->rows, 3);
  ASSERT_EQ(D.total(), 5u);
  K->convertTo(*K, CV_64F);
  D.convertTo(D, CV_64F);
  dist->assign(D.ptr<double>(), D.ptr<double>() + 5);
}

// One realistic camera per model, all 640x480.
std::vector<TestCamera> RealisticCameras() {
  cv::Mat K;
  std::vector<double> plumb;
  cv::Size size;
  LoadLeftIntrinsics(&K, &plumb, &size);
  std::vector<TestCamera> cams;
  cams.push_back(MakeTestCamera("pinhole", ModelId::kPinhole, K, {}, size.width, size.height));
  cams.push_back(MakeTestCamera("plumb_bob", ModelId::kPlumbBob, K, plumb, size.width, size.height));
  // A moderate barrel lens as OpenCV's CALIB_RATIONAL_MODEL typically fits it: numerator and denominator both
  // large, net radial factor ~0.84 at the image corner; monotonic far beyond the image.
  cams.push_back(MakeTestCamera("rational_polynomial", ModelId::kRationalPolynomial, K,
                                {1.21, 0.31, 0.0009, -0.0004, 0.0043, 1.46, 0.58, 0.041}, size.width, size.height));
  // A typical ~120-degree (horizontal) fisheye on 640x480: f = 305 px, corner at ~77 degrees off axis.
  cv::Mat Kf = (cv::Mat_<double>(3, 3) << 305.0, 0, 318.4, 0, 305.0, 241.7, 0, 0, 1);
  cams.push_back(MakeTestCamera("equidistant", ModelId::kEquidistant, Kf, {-0.0102, 0.0451, -0.0412, 0.0081},
                                size.width, size.height));
  return cams;
}

// ---- OpenCV as the reference ---------------------------------------------------------------------

void CvProject(const TestCamera& c, const std::vector<cv::Point3d>& pts, std::vector<cv::Point2d>* uv,
               cv::Mat* jacobian = nullptr) {
  const cv::Vec3d rvec(0, 0, 0), tvec(0, 0, 0);
  if (c.cam.model() == ModelId::kEquidistant) {
    if (jacobian)
      cv::fisheye::projectPoints(pts, *uv, rvec, tvec, c.K, c.D, 0.0, *jacobian);
    else
      cv::fisheye::projectPoints(pts, *uv, rvec, tvec, c.K, c.D);
  } else {
    if (jacobian)
      cv::projectPoints(pts, rvec, tvec, c.K, c.D, *uv, *jacobian);
    else
      cv::projectPoints(pts, rvec, tvec, c.K, c.D, *uv);
  }
}

const cv::TermCriteria kStrict(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14);

// Normalized (R = I, P = none) undistortion by OpenCV with the given criteria. criteria.type == 0 means
// "OpenCV's default" for the model (5 fixed iterations for the pinhole family, 10 / 1e-8 for fisheye).
void CvUndistort(const TestCamera& c, const std::vector<cv::Point2d>& px, std::vector<cv::Point2d>* out,
                 const cv::TermCriteria& criteria) {
  if (c.cam.model() == ModelId::kEquidistant) {
    if (criteria.type == 0)
      cv::fisheye::undistortPoints(px, *out, c.K, c.D);
    else
      cv::fisheye::undistortPoints(px, *out, c.K, c.D, cv::noArray(), cv::noArray(), criteria);
  } else {
    if (criteria.type == 0)
      cv::undistortPoints(px, *out, c.K, c.D);
    else
      cv::undistortPoints(px, *out, c.K, c.D, cv::noArray(), cv::noArray(), criteria);
  }
}

// Every pixel centre of the image plus the outer edges (-0.5 and size - 0.5), so borders and corners are in.
std::vector<cv::Point2d> DenseImageGrid(int w, int h) {
  std::vector<double> us{-0.5}, vs{-0.5};
  for (int u = 0; u < w; ++u) us.push_back(u);
  for (int v = 0; v < h; ++v) vs.push_back(v);
  us.push_back(w - 0.5);
  vs.push_back(h - 0.5);
  std::vector<cv::Point2d> px;
  px.reserve(us.size() * vs.size());
  for (double v : vs)
    for (double u : us) px.emplace_back(u, v);
  return px;
}

// 3D points that image inside the picture: a random pixel, its ray from OpenCV (strict criteria, independent
// of our unprojection), scaled to a random depth in [0.5, 20] m.
std::vector<cv::Point3d> RandomInViewPoints(const TestCamera& c, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-0.5, c.cam.width() - 0.5), V(-0.5, c.cam.height() - 0.5), Z(0.5, 20.0);
  std::vector<cv::Point2d> px(n), rays;
  for (auto& p : px) p = {U(rng), V(rng)};
  CvUndistort(c, px, &rays, kStrict);
  std::vector<cv::Point3d> pts(n);
  for (int i = 0; i < n; ++i) {
    const double z = Z(rng);
    pts[i] = {rays[i].x * z, rays[i].y * z, z};
  }
  return pts;
}

// ---- ProjectMany == cv::projectPoints ----------------------------------------------------------

TEST(Models, ProjectManyMatchesOpenCV) {
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const int n = 10000;
    const std::vector<cv::Point3d> pts = RandomInViewPoints(c, n, 42);
    std::vector<cv::Point2d> ref;
    CvProject(c, pts, &ref);
    std::vector<double> ours(2 * n);
    c.cam.ProjectMany(&pts[0].x, n, ours.data());
    double max_err = 0;
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      max_err = std::max({max_err, std::abs(ours[2 * i] - ref[i].x), std::abs(ours[2 * i + 1] - ref[i].y)});
      if (ref[i].x > -1 && ref[i].x < c.cam.width() && ref[i].y > -1 && ref[i].y < c.cam.height()) ++inside;
      // Project (single point) agrees bit for bit with ProjectMany.
      Eigen::Vector2d uv;
      ASSERT_TRUE(c.cam.Project(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z), &uv));
      ASSERT_EQ(uv.x(), ours[2 * i]);
      ASSERT_EQ(uv.y(), ours[2 * i + 1]);
    }
    std::cout << "[ProjectMany vs OpenCV] " << c.label << ": max |diff| = " << max_err << " px over " << n
              << " points\n";
    EXPECT_LT(max_err, 1e-9);
    EXPECT_EQ(inside, n) << "the random points are meant to be in view";
  }
}

TEST(Models, PointsBehindTheCameraAreNotImaged) {
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const std::vector<Eigen::Vector3d> behind{{0, 0, 0},       {0.1, 0.2, 0},   {0, 0, -1},
                                              {0.3, -0.2, -2}, {0, 0, -1e-300}, {1, 1, kNaN}};
    for (const auto& p : behind) {
      Eigen::Vector2d uv(7, 8);
      EXPECT_FALSE(c.cam.Project(p, &uv)) << p.transpose();
      EXPECT_EQ(uv, Eigen::Vector2d(7, 8)) << "uv must be left untouched";
      Eigen::Matrix<double, 2, 3> Jp;
      Eigen::MatrixXd Jk;
      EXPECT_FALSE(c.cam.ProjectJacobians(p, &uv, &Jp, &Jk));
    }
    // ProjectMany: NaN rows for those, normal rows around them.
    std::vector<double> pts;
    for (const auto& p : behind) pts.insert(pts.end(), {p.x(), p.y(), p.z(), 0.01, -0.02, 3.0});
    std::vector<double> out(2 * pts.size() / 3);
    c.cam.ProjectMany(pts.data(), pts.size() / 3, out.data());
    for (std::size_t i = 0; i < behind.size(); ++i) {
      EXPECT_TRUE(std::isnan(out[4 * i]) && std::isnan(out[4 * i + 1]));
      EXPECT_TRUE(std::isfinite(out[4 * i + 2]) && std::isfinite(out[4 * i + 3]));
    }
  }
}

// ---- Unproject --------------------------------------------------------------------------------------

TEST(Models, UnprojectRoundTripOverTheWholeImage) {
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const std::vector<cv::Point2d> px = DenseImageGrid(c.cam.width(), c.cam.height());
    const std::size_t n = px.size();
    std::vector<double> rays(3 * n), back(2 * n);
    const std::size_t failed = c.cam.UnprojectMany(&px[0].x, n, rays.data());
    EXPECT_EQ(failed, 0u) << "Newton must converge everywhere for realistic coefficients";
    std::size_t nan_count = 0;
    for (std::size_t i = 0; i < n; ++i) nan_count += std::isnan(rays[3 * i]) ? 1 : 0;
    EXPECT_EQ(nan_count, 0u);
    c.cam.ProjectMany(rays.data(), n, back.data());
    double max_err = 0, sum2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(rays[3 * i + 2], 1.0);
      const double e = std::hypot(back[2 * i] - px[i].x, back[2 * i + 1] - px[i].y);
      max_err = std::max(max_err, e);
      sum2 += e * e;
    }
    EXPECT_LT(max_err, 1e-6);

    // OpenCV's rays, strict criteria: where they converged (their own reprojection, by cv::projectPoints, is
    // within 1e-6 px) they must agree with ours.
    std::vector<cv::Point2d> cv_rays, cv_back;
    CvUndistort(c, px, &cv_rays, kStrict);
    std::vector<cv::Point3d> cv_pts(n);
    for (std::size_t i = 0; i < n; ++i) cv_pts[i] = {cv_rays[i].x, cv_rays[i].y, 1.0};
    CvProject(c, cv_pts, &cv_back);
    std::size_t cv_converged = 0;
    double max_ray_diff = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::hypot(cv_back[i].x - px[i].x, cv_back[i].y - px[i].y) > 1e-6) continue;
      ++cv_converged;
      max_ray_diff =
          std::max({max_ray_diff, std::abs(cv_rays[i].x - rays[3 * i]), std::abs(cv_rays[i].y - rays[3 * i + 1])});
    }
    EXPECT_LT(max_ray_diff, 1e-6);
    EXPECT_EQ(cv_converged, n) << "OpenCV with 100 iterations is expected to converge on realistic input too";

    // For information: OpenCV's default undistortPoints (5 iterations; fisheye 10 / 1e-8).
    std::vector<cv::Point2d> def_rays, def_back;
    CvUndistort(c, px, &def_rays, cv::TermCriteria());
    for (std::size_t i = 0; i < n; ++i) cv_pts[i] = {def_rays[i].x, def_rays[i].y, 1.0};
    CvProject(c, cv_pts, &def_back);
    double def_max = 0, def_sum2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = std::hypot(def_back[i].x - px[i].x, def_back[i].y - px[i].y);
      def_max = std::max(def_max, e);
      def_sum2 += e * e;
    }
    std::cout << std::setprecision(3) << "[round trip over " << n << " pixels] " << c.label << ": ours max " << max_err
              << " px, RMS " << std::sqrt(sum2 / n) << " | OpenCV default undistortPoints max " << def_max
              << " px, RMS " << std::sqrt(def_sum2 / n) << " | ours vs OpenCV strict: max ray diff " << max_ray_diff
              << " (" << cv_converged << "/" << n << " converged)\n";
  }
}

TEST(Models, UnprojectAgreesWithUndistortPointsWithoutRP) {
  // UndistortPoints(R = I, P = null) is Unproject's (x, y).
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const std::vector<cv::Point2d> px{{0, 0}, {639, 479}, {320.5, 10.25}, {c.cam.cx(), c.cam.cy()}};
    std::vector<double> out(2 * px.size());
    EXPECT_EQ(c.cam.UndistortPoints(&px[0].x, px.size(), Eigen::Matrix3d::Identity(), nullptr, out.data()), 0u);
    for (std::size_t i = 0; i < px.size(); ++i) {
      Eigen::Vector3d ray;
      ASSERT_TRUE(c.cam.Unproject(Eigen::Vector2d(px[i].x, px[i].y), &ray));
      EXPECT_EQ(out[2 * i], ray.x());
      EXPECT_EQ(out[2 * i + 1], ray.y());
    }
    // The principal point is the optical axis.
    Eigen::Vector3d axis;
    ASSERT_TRUE(c.cam.Unproject(Eigen::Vector2d(c.cam.cx(), c.cam.cy()), &axis));
    EXPECT_NEAR(axis.x(), 0, 1e-15);
    EXPECT_NEAR(axis.y(), 0, 1e-15);
  }
}

// ---- Jacobians ----------------------------------------------------------------------------------------

// Relative error per entry, max_ij |A - B| / max(|B_ij|, floor * max_i |B_kj|): each entry against its own size,
// with a floor at 1e-4 of its column's largest magnitude over all sampled points, so that entries which are
// essentially 0 (distortion derivatives at points near the axis) are not judged against their rounding noise.
double RelErr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double floor = 1e-4) {
  double worst = 0;
  for (int c = 0; c < A.cols(); ++c) {
    const double col_scale = std::max(B.col(c).cwiseAbs().maxCoeff(), 1e-300);
    for (int r = 0; r < A.rows(); ++r)
      worst = std::max(worst, std::abs(A(r, c) - B(r, c)) / std::max(std::abs(B(r, c)), floor * col_scale));
  }
  return worst;
}

TEST(Models, ProjectJacobiansMatchFiniteDifferencesAndOpenCV) {
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const int n = 300;
    std::vector<cv::Point3d> pts = RandomInViewPoints(c, n, 7);
    pts[0] = {0, 0, 2.5};  // exactly on the optical axis (the equidistant model's series branch)
    pts[1] = {1e-9, -2e-9, 1.0};
    const int np = c.cam.num_params();
    // OpenCV's analytic Jacobian: columns rvec(3) tvec(3) f(2) c(2) dist (pinhole family), or
    // f(2) c(2) k(4) rvec(3) tvec(3) alpha(1) (fisheye). With rvec = tvec = 0, d/dtvec == d/dpoint.
    std::vector<cv::Point2d> ref_uv;
    cv::Mat jac;
    CvProject(c, pts, &ref_uv, &jac);
    const bool fisheye = c.cam.model() == ModelId::kEquidistant;
    const int cv_params_col = fisheye ? 0 : 6, cv_point_col = fisheye ? 11 : 3;
    ASSERT_EQ(jac.rows, 2 * n);
    ASSERT_GE(jac.cols, cv_params_col + np);

    // All points' Jacobians stacked (2n rows), ours / finite differences / OpenCV.
    Eigen::MatrixXd Jp_all(2 * n, 3), Jp_fd_all(2 * n, 3), Jp_cv_all(2 * n, 3);
    Eigen::MatrixXd Jk_all(2 * n, np), Jk_fd_all(2 * n, np), Jk_cv_all(2 * n, np);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p(pts[i].x, pts[i].y, pts[i].z);
      Eigen::Vector2d uv;
      Eigen::Matrix<double, 2, 3> Jp;
      Eigen::MatrixXd Jk;
      ASSERT_TRUE(c.cam.ProjectJacobians(p, &uv, &Jp, &Jk));
      ASSERT_EQ(Jk.rows(), 2);
      ASSERT_EQ(Jk.cols(), np);
      Eigen::Vector2d uv_plain;
      ASSERT_TRUE(c.cam.Project(p, &uv_plain));
      EXPECT_NEAR((uv - uv_plain).norm(), 0, 1e-12);

      // Central differences in the point: step 1e-5 of its size (truncation ~1e-10 relative, rounding ~1e-10).
      Eigen::Matrix<double, 2, 3> Jp_fd;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-5 * p.norm();
        Eigen::Vector3d a = p, b = p;
        a[k] += h;
        b[k] -= h;
        Eigen::Vector2d ua, ub;
        ASSERT_TRUE(c.cam.Project(a, &ua) && c.cam.Project(b, &ub));
        Jp_fd.col(k) = (ua - ub) / (2 * h);
      }
      // Central differences in the parameters: fx fy cx cy enter linearly (step 1e-3 px); the distortion
      // coefficients are O(0.01..1) (step 1e-4: truncation <~1e-8 relative for the rational denominator,
      // rounding of the ~500 px result ~2e-10 px/unit).
      Eigen::MatrixXd Jk_fd(2, np);
      for (int k = 0; k < np; ++k) {
        const double h = k < 4 ? 1e-3 : 1e-4;
        std::vector<double> pa = c.cam.params(), pb = c.cam.params();
        pa[k] += h;
        pb[k] -= h;
        const CameraModel ca(c.cam.model(), c.cam.width(), c.cam.height(), pa);
        const CameraModel cb(c.cam.model(), c.cam.width(), c.cam.height(), pb);
        Eigen::Vector2d ua, ub;
        ASSERT_TRUE(ca.Project(p, &ua) && cb.Project(p, &ub));
        Jk_fd.col(k) = (ua - ub) / (2 * h);
      }
      Eigen::Matrix<double, 2, 3> Jp_cv;
      Eigen::MatrixXd Jk_cv(2, np);
      for (int r = 0; r < 2; ++r) {
        for (int k = 0; k < 3; ++k) Jp_cv(r, k) = jac.at<double>(2 * i + r, cv_point_col + k);
        for (int k = 0; k < np; ++k) Jk_cv(r, k) = jac.at<double>(2 * i + r, cv_params_col + k);
      }
      Jp_all.middleRows<2>(2 * i) = Jp;
      Jp_fd_all.middleRows<2>(2 * i) = Jp_fd;
      Jp_cv_all.middleRows<2>(2 * i) = Jp_cv;
      Jk_all.middleRows<2>(2 * i) = Jk;
      Jk_fd_all.middleRows<2>(2 * i) = Jk_fd;
      Jk_cv_all.middleRows<2>(2 * i) = Jk_cv;
    }
    const double worst_fd_point = RelErr(Jp_all, Jp_fd_all), worst_fd_params = RelErr(Jk_all, Jk_fd_all);
    const double worst_cv_point = RelErr(Jp_all, Jp_cv_all), worst_cv_params = RelErr(Jk_all, Jk_cv_all);
    std::cout << "[Jacobians] " << c.label << ": rel. error vs finite differences d_point " << worst_fd_point
              << ", d_params " << worst_fd_params << " | vs OpenCV d_point " << worst_cv_point << ", d_params "
              << worst_cv_params << "\n";
    EXPECT_LT(worst_fd_point, 1e-6);
    EXPECT_LT(worst_fd_params, 1e-6);
    EXPECT_LT(worst_cv_point, 1e-6);
    EXPECT_LT(worst_cv_params, 1e-6);
  }
}

TEST(Models, JacobianOnTheOpticalAxisIsExact) {
  // At (0, 0, Z) every model is K / Z to first order: du/dX = fx / Z, dv/dY = fy / Z, nothing else.
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    const double Z = 4.0;
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> Jp;
    ASSERT_TRUE(c.cam.ProjectJacobians(Eigen::Vector3d(0, 0, Z), &uv, &Jp, nullptr));
    EXPECT_EQ(uv, Eigen::Vector2d(c.cam.cx(), c.cam.cy()));
    Eigen::Matrix<double, 2, 3> expected;
    expected << c.cam.fx() / Z, 0, 0, 0, c.cam.fy() / Z, 0;
    EXPECT_LT((Jp - expected).cwiseAbs().maxCoeff(), 1e-12) << Jp;
    EXPECT_TRUE(Jp.allFinite());
  }
}

// ---- the lecture's exercise ---------------------------------------------------------------------

TEST(Models, LectureExercisePinhole) {
  Eigen::Matrix3d K;
  K << 525, 0, 320, 0, 525, 240, 0, 0, 1;
  const CameraModel cam = CameraModel::FromK(ModelId::kPinhole, K, {}, 640, 480);
  const Eigen::Vector3d X(1.2, 4.5, 0.6);

  // Camera at the origin: u = 525 * 1.2 / 0.6 + 320, v = 525 * 4.5 / 0.6 + 240.
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.Project(X, &uv));
  EXPECT_DOUBLE_EQ(uv.x(), 1370.0);
  EXPECT_DOUBLE_EQ(uv.y(), 4177.5);

  // Camera moved 0.1 m along +y and 1 m along -z: centre C = (0, 0.1, -1), R = I, so cam_from_world.t = -C and
  // the point is (1.2, 4.4, 1.6) in the camera frame.
  const Eigen::Vector3d C(0, 0.1, -1);
  const Rigid3d cam_from_world(Eigen::Matrix3d::Identity(), -C);
  EXPECT_NEAR((cam_from_world.InverseOrigin() - C).norm(), 0, 1e-15);
  const Eigen::Vector3d X_cam = cam_from_world * X;
  EXPECT_NEAR((X_cam - Eigen::Vector3d(1.2, 4.4, 1.6)).norm(), 0, 1e-15);
  ASSERT_TRUE(cam.Project(X_cam, &uv));
  EXPECT_NEAR(uv.x(), 713.75, 1e-9);
  EXPECT_NEAR(uv.y(), 1683.75, 1e-9);

  // The ray of that pixel starts at C and every point on it images back onto the pixel.
  const Ray ray = PixelRay(cam, cam_from_world, uv);
  EXPECT_NEAR((ray.origin - C).norm(), 0, 1e-15);
  EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-15);
  EXPECT_NEAR(ray.direction.cross((X - C).normalized()).norm(), 0, 1e-12) << "the ray passes through X";
  for (double s : {0.01, 0.5, 1.0, 2.0, 10.0, 1e3}) {
    Eigen::Vector2d back;
    ASSERT_TRUE(cam.Project(cam_from_world * ray.At(s), &back)) << s;
    EXPECT_NEAR((back - uv).norm(), 0, 1e-9) << "s = " << s;
  }
}

TEST(Models, PixelRayOfADistortedRotatedCamera) {
  // Same property for every realistic model and a general pose.
  const Rigid3d cam_from_world(RodriguesToMatrix(Eigen::Vector3d(0.3, -1.1, 0.4)), Eigen::Vector3d(0.5, -2, 1.5));
  for (const TestCamera& c : RealisticCameras()) {
    SCOPED_TRACE(c.label);
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 479), Eigen::Vector2d(100.5, 400.25),
                                      Eigen::Vector2d(c.cam.cx(), c.cam.cy())}) {
      const Ray ray = PixelRay(c.cam, cam_from_world, px);
      EXPECT_NEAR((ray.origin - cam_from_world.InverseOrigin()).norm(), 0, 1e-12);
      EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-15);
      for (double s : {0.1, 1.0, 7.0, 100.0}) {
        Eigen::Vector2d back;
        ASSERT_TRUE(c.cam.Project(cam_from_world * ray.At(s), &back));
        EXPECT_NEAR((back - px).norm(), 0, 1e-8) << "s = " << s;
      }
      // Behind the camera: nothing.
      Eigen::Vector2d back;
      EXPECT_FALSE(c.cam.Project(cam_from_world * ray.At(-1.0), &back));
    }
  }
}

// ---- bad input -------------------------------------------------------------------------------------

TEST(Models, ConstructorRejectsBadInput) {
  const std::vector<double> k4{500, 500, 320, 240};
  EXPECT_NO_THROW(CameraModel(ModelId::kPinhole, 640, 480, k4));
  // Wrong parameter counts.
  EXPECT_THROW(CameraModel(ModelId::kPinhole, 640, 480, {500, 500, 320}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPinhole, 640, 480, {500, 500, 320, 240, 0.1}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPlumbBob, 640, 480, k4), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPlumbBob, 640, 480, {500, 500, 320, 240, 0.1, 0.01, 0, 0}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kRationalPolynomial, 640, 480, {500, 500, 320, 240, 0, 0, 0, 0, 0}),
               InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kEquidistant, 640, 480, {500, 500, 320, 240, 0, 0, 0, 0, 0}), InvalidArgument);
  // Non-finite values, zero and negative focal lengths, negative size, unknown model id.
  EXPECT_THROW(CameraModel(ModelId::kPinhole, 640, 480, {kNaN, 500, 320, 240}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPlumbBob, 640, 480, {500, 500, 320, 240, 0.1, HUGE_VAL, 0, 0, 0}),
               InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPinhole, 640, 480, {0, 500, 320, 240}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPinhole, 640, 480, {500, 0, 320, 240}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPinhole, 640, 480, {-500, 500, 320, 240}), InvalidArgument);
  EXPECT_THROW(CameraModel(ModelId::kPinhole, -1, 480, k4), InvalidArgument);
  EXPECT_THROW(CameraModel(static_cast<ModelId>(17), 640, 480, k4), InvalidArgument);
}

TEST(Models, FromKRejectsBadInput) {
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 510, 240, 0, 0, 1;
  // Accepted distortion counts: plumb_bob takes 0, 4 or 5; the others exactly theirs.
  EXPECT_EQ(CameraModel::FromK(ModelId::kPlumbBob, K, {}, 640, 480).dist(), std::vector<double>(5, 0.0));
  EXPECT_EQ(CameraModel::FromK(ModelId::kPlumbBob, K, {0.1, 0.2, 0.3, 0.4}, 640, 480).dist(),
            (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.0}));
  const CameraModel c5 = CameraModel::FromK(ModelId::kPlumbBob, K, {0.1, 0.2, 0.3, 0.4, 0.5}, 640, 480);
  EXPECT_EQ(c5.params(), (std::vector<double>{500, 510, 320, 240, 0.1, 0.2, 0.3, 0.4, 0.5}));
  EXPECT_EQ(c5.K(), K);
  EXPECT_NO_THROW(CameraModel::FromK(ModelId::kRationalPolynomial, K, std::vector<double>(8, 0.0), 640, 480));
  EXPECT_NO_THROW(CameraModel::FromK(ModelId::kEquidistant, K, std::vector<double>(4, 0.0), 640, 480));
  // Wrong counts.
  for (std::size_t nd : {1u, 2u, 3u, 6u, 8u}) {
    EXPECT_THROW(CameraModel::FromK(ModelId::kPlumbBob, K, std::vector<double>(nd, 0.0), 640, 480), InvalidArgument)
        << nd;
  }
  for (std::size_t nd : {0u, 4u, 5u, 12u, 14u}) {
    EXPECT_THROW(CameraModel::FromK(ModelId::kRationalPolynomial, K, std::vector<double>(nd, 0.0), 640, 480),
                 InvalidArgument)
        << nd;
  }
  for (std::size_t nd : {0u, 3u, 5u}) {
    EXPECT_THROW(CameraModel::FromK(ModelId::kEquidistant, K, std::vector<double>(nd, 0.0), 640, 480), InvalidArgument)
        << nd;
  }
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, K, {0.0}, 640, 480), InvalidArgument);
  // Skew, malformed K, non-finite values, zero focal length.
  Eigen::Matrix3d bad = K;
  bad(0, 1) = 0.5;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  bad = K;
  bad(2, 2) = 2;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  bad = K;
  bad(1, 0) = 1e-3;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  bad = K;
  bad(2, 0) = 1e-3;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  bad = K;
  bad(0, 2) = kNaN;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  bad = K;
  bad(1, 1) = HUGE_VAL;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  EXPECT_THROW(CameraModel::FromK(ModelId::kPlumbBob, K, {0.1, kNaN, 0, 0, 0}, 640, 480), InvalidArgument);
  EXPECT_THROW(CameraModel::FromK(ModelId::kEquidistant, K, {0.1, 0, -HUGE_VAL, 0}, 640, 480), InvalidArgument);
  bad = K;
  bad(0, 0) = 0;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPinhole, bad, {}, 640, 480), InvalidArgument);
  bad = K;
  bad(1, 1) = 0;
  EXPECT_THROW(CameraModel::FromK(ModelId::kPlumbBob, bad, {}, 640, 480), InvalidArgument);
}

TEST(Models, ModelNames) {
  for (ModelId id : {ModelId::kPinhole, ModelId::kPlumbBob, ModelId::kRationalPolynomial, ModelId::kEquidistant}) {
    EXPECT_EQ(ParseModelName(ModelName(id)), id);
  }
  EXPECT_STREQ(ModelName(ModelId::kPlumbBob), "plumb_bob");
  EXPECT_STREQ(ModelName(ModelId::kRationalPolynomial), "rational_polynomial");
  EXPECT_EQ(ParseModelName("fisheye"), ModelId::kEquidistant);
  EXPECT_EQ(NumDistortion(ModelId::kPinhole), 0);
  EXPECT_EQ(NumDistortion(ModelId::kPlumbBob), 5);
  EXPECT_EQ(NumDistortion(ModelId::kRationalPolynomial), 8);
  EXPECT_EQ(NumDistortion(ModelId::kEquidistant), 4);
  for (const char* bad : {"", "Pinhole", "kannala_brandt", "plumb-bob", "fisheye ", "radtan"}) {
    EXPECT_THROW(ParseModelName(bad), InvalidArgument) << "'" << bad << "'";
  }
  try {
    ParseModelName("opencv_fisheye", "camera.model");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("camera.model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("opencv_fisheye"), std::string::npos) << e.what();
  }
}

TEST(Models, DefaultCameraAndEquality) {
  const CameraModel def;
  EXPECT_EQ(def.model(), ModelId::kPinhole);
  EXPECT_EQ(def.width(), 0);
  EXPECT_EQ(def.params(), (std::vector<double>{1, 1, 0, 0}));
  const std::vector<TestCamera> cams = RealisticCameras();
  CameraModel a = cams[1].cam, b = cams[1].cam;
  EXPECT_EQ(a, b);
  b.set_rectification(RodriguesToMatrix(Eigen::Vector3d(0, 0, 0.01)));
  EXPECT_NE(a, b);
  b = a;
  b.name = "left";
  EXPECT_NE(a, b);
  EXPECT_NE(cams[0].cam, cams[1].cam);
  // projection(): [K | 0] unless set.
  EXPECT_FALSE(a.has_projection());
  Matrix34d P0 = Matrix34d::Zero();
  P0.leftCols<3>() = a.K();
  EXPECT_EQ(a.projection(), P0);
  Matrix34d P = P0;
  P(0, 3) = -42.0;
  a.set_projection(P);
  EXPECT_TRUE(a.has_projection());
  EXPECT_EQ(a.projection(), P);
  a.clear_projection();
  EXPECT_EQ(a.projection(), P0);
  P(1, 1) = kNaN;
  EXPECT_THROW(a.set_projection(P), InvalidArgument);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(0, 0) = HUGE_VAL;
  EXPECT_THROW(a.set_rectification(R), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
