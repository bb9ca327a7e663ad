// Structured-light model pieces: the scene ray caster against closed-form depths, the speckle simulator's
// geometry (dots move along rows by f b (1/Z - 1/Z0), shadows), determinism, the decoder's sign convention,
// and the Kinect raw conversion against the published formula.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sanitizer_scale.h"
#include "speckle_scenes.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

using namespace speckle_test;

TEST(Scene, PlaneDepthMatchesClosedForm) {
  // A tilted plane n . X = c seen by a pinhole camera: Z(x, y) = c / (n . ((x - cx)/f, (y - cy)/f, 1)).
  const Scene scene = TiltedPlane(2.0, 25.0, -10.0);
  const ScenePlane& p = scene.planes()[0];
  const CameraModel cam = KinectIr();
  const cv::Mat depth = RenderDepth(scene, cam, Rigid3d());
  double worst = 0.0;
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 5) {
      const Eigen::Vector3d ray((x - cam.cx()) / cam.fx(), (y - cam.cy()) / cam.fy(), 1.0);
      worst = std::max(worst, std::abs(depth.at<float>(y, x) - p.offset / p.normal.dot(ray)));
    }
  EXPECT_LT(worst, 1e-5);
}

TEST(Scene, BoxDepthWithPoseAndDistortion) {
  // An axis-aligned box face at Z = 1.5 fills the image centre; the camera is moved by a pose and has
  // distortion: the depth through each pixel's (distorted) ray is the face's Z in the camera frame.
  Scene scene;
  SceneBox box;
  box.world_from_box.t = Eigen::Vector3d(0.1, 0.0, 1.5 + 0.25);
  box.size = Eigen::Vector3d(2.0, 2.0, 0.5);
  scene.AddBox(box);
  const CameraModel cam(ModelId::kPlumbBob, 640, 480, {580.0, 580.0, 319.5, 239.5, -0.2, 0.05, 0.001, 0.0, 0.0});
  const Rigid3d cam_from_world(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 0.5));  // 0.5 m back
  const cv::Mat depth = RenderDepth(scene, cam, cam_from_world);
  EXPECT_NEAR(depth.at<float>(240, 320), 2.0, 1e-6);
  EXPECT_NEAR(depth.at<float>(100, 100), 2.0, 1e-6);
  // The face spans x in [-0.9, 1.1] m at Z = 2: the left image edge ray (x' about -0.62 with distortion)
  // reaches -1.2 m, beyond the face: it sees nothing.
  EXPECT_TRUE(std::isnan(depth.at<float>(240, 0)));
  // A camera looking away sees nothing.
  const Rigid3d away(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero());
  EXPECT_EQ(cv::countNonZero(RenderDepth(scene, cam, away) == RenderDepth(scene, cam, away)), 0);
}

TEST(Scene, RejectsBadPrimitives) {
  Scene s;
  EXPECT_THROW(s.AddPlane({Eigen::Vector3d::Zero(), 1.0, 1.0}), InvalidArgument);
  EXPECT_THROW(s.AddBox({Rigid3d(), Eigen::Vector3d(0.1, -1.0, 0.1), 1.0}), InvalidArgument);
  EXPECT_THROW(s.AddPlane({Eigen::Vector3d::UnitZ(), 1.0, 1.5}), InvalidArgument);
}

TEST(SpeckleModel, DisparitySignConvention) {
  const StructuredLightGeometry g = Geometry();
  // Nearer than Z0: positive; at Z0: zero; beyond: negative, and 1/Z = 1/Z0 + d / (f b).
  EXPECT_GT(SpeckleDisparityFromDepth(g, 0.8), 0.0);
  EXPECT_DOUBLE_EQ(SpeckleDisparityFromDepth(g, g.z0), 0.0);
  EXPECT_LT(SpeckleDisparityFromDepth(g, 3.0), 0.0);
  EXPECT_NEAR(SpeckleDisparityFromDepth(g, 2.0), 580.0 * 0.075 * (0.5 - 1.0), 1e-12);
  for (double z : {0.5, 1.0, 2.5, 4.0})
    EXPECT_NEAR(SpeckleDepthFromDisparity(g, SpeckleDisparityFromDepth(g, z)), z, 1e-12);
  EXPECT_TRUE(std::isnan(SpeckleDepthFromDisparity(g, -43.5)));  // 1/Z = 0: infinitely far, no depth
  int lo, n;
  SpeckleDisparityRange(g, 0.5, 5.0, &lo, &n);
  EXPECT_LE(lo, SpeckleDisparityFromDepth(g, 5.0) - 1.0);
  EXPECT_GE(lo + n - 1, SpeckleDisparityFromDepth(g, 0.5) + 1.0);
}

// Column shift of the simulated image of a fronto-parallel plane against the reference, measured by
// OpenCV's phase correlation (an independent estimator): it must be x - x_ref = f b (1/Z - 1/Z0).
TEST(SpeckleSimulator, DotsMoveAlongRowsByTheModel) {
  SpeckleProjector proj(KinectIr(), kBaseline);
  SpeckleRenderOptions o;
  o.electrons_per_dn = 0.0;  // noise-free
  const cv::Mat ref = SpeckleReference(proj, kZ0, o);
  // Depths of whole-pixel shifts: phase correlation is exact there (its sub-pixel peak is biased).
  for (double d : {10.0, -15.0, -30.0}) {
    const double z = 1.0 / (1.0 / kZ0 + d / (580.0 * kBaseline));
    Scene s;
    s.AddPlane({Eigen::Vector3d::UnitZ(), z, 1.0});
    const SpeckleFrame f = SimulateSpeckle(s, proj, Rigid3d(), o);
    cv::Mat a, b, window;
    const cv::Rect roi(120, 40, 400, 400);  // away from the borders the shift empties
    f.ir(roi).convertTo(a, CV_64F);
    ref(roi).convertTo(b, CV_64F);
    cv::createHanningWindow(window, a.size(), CV_64F);
    // phaseCorrelate(src1, src2) returns the shift of src2 relative to src1.
    const cv::Point2d shift = cv::phaseCorrelate(b, a, window);
    EXPECT_NEAR(shift.x, SpeckleDisparityFromDepth(Geometry(), z), 0.02) << "Z = " << z;
    EXPECT_NEAR(shift.y, 0.0, 0.02) << "Z = " << z;
  }
}

TEST(SpeckleSimulator, DeterministicForASeedAndThreadCount) {
  const Scene scene = BoxScene();
  // Under the sanitizers a quarter-size IR camera (the same field of view): the same code, a quarter of the rays.
  const CameraModel ir = test_support::kSanitizerBuild
                             ? CameraModel(ModelId::kPinhole, 320, 240, {290.0, 290.0, 159.5, 119.5})
                             : KinectIr();
  SpeckleProjector proj(ir, kBaseline);
  SpeckleRenderOptions o;
  o.num_threads = 1;
  const SpeckleFrame a = SimulateSpeckle(scene, proj, Rigid3d(), o);
  o.num_threads = 2;
  const SpeckleFrame b = SimulateSpeckle(scene, proj, Rigid3d(), o);
  EXPECT_EQ(cv::norm(a.ir, b.ir, cv::NORM_INF), 0.0);
  o.noise_seed = 2;
  const SpeckleFrame c = SimulateSpeckle(scene, proj, Rigid3d(), o);
  EXPECT_GT(cv::norm(a.ir, c.ir, cv::NORM_L1), 0.0);
  SpecklePatternOptions p;
  p.seed = 9;
  SpeckleProjector other(ir, kBaseline, 0.4, p);
  EXPECT_GT(cv::norm(proj.pattern(), other.pattern(), cv::NORM_L1), 0.0);
  SpeckleProjector same(ir, kBaseline);
  EXPECT_EQ(cv::norm(proj.pattern(), same.pattern(), cv::NORM_INF), 0.0);
}

// The box's shadow on the wall: a wall point is dark exactly when the segment from it to the projector
// centre crosses the box (checked by an independent segment-box test here).
TEST(SpeckleSimulator, ShadowsWhereTheProjectorIsBlocked) {
  Scene scene;
  scene.AddPlane({Eigen::Vector3d::UnitZ(), 2.0, 1.0});
  SceneBox box;
  box.world_from_box.t = Eigen::Vector3d(0.0, 0.0, 1.0);
  box.size = Eigen::Vector3d(0.3, 0.3, 0.3);
  scene.AddBox(box);
  SpeckleProjector proj(KinectIr(), kBaseline);
  const SpeckleFrame f = SimulateSpeckle(scene, proj, Rigid3d());
  const CameraModel cam = KinectIr();
  int shadow = 0, checked = 0;
  for (int y = 0; y < 480; y += 3)
    for (int x = 0; x < 640; x += 3) {
      const float z = f.depth.at<float>(y, x);
      if (std::abs(z - 2.0f) > 1e-4f) continue;  // wall pixels only
      const Eigen::Vector3d p = z * Eigen::Vector3d((x - cam.cx()) / cam.fx(), (y - cam.cy()) / cam.fy(), 1.0);
      // Segment p -> (b, 0, 0): x and y are linear in z; it is blocked when some z in the box's depth span
      // [0.85, 1.15] has |x(z)| <= 0.15 and |y(z)| <= 0.15 (intervals intersected in closed form).
      double lo = 0.85, hi = 1.15;
      auto clip = [&](double at2, double at0) {  // value at z = 2 and at z = 0, must stay in [-0.15, 0.15]
        const double slope = (at2 - at0) / 2.0;  // v(z) = at0 + slope z
        if (slope == 0.0) {
          if (std::abs(at0) > 0.15) hi = lo - 1.0;
          return;
        }
        double a = (-0.15 - at0) / slope, b = (0.15 - at0) / slope;
        if (a > b) std::swap(a, b);
        lo = std::max(lo, a);
        hi = std::min(hi, b);
      };
      clip(p.x(), kBaseline);
      clip(p.y(), 0.0);
      const bool blocked = lo <= hi;
      if (blocked) ++shadow;
      ++checked;
      EXPECT_EQ(f.lit.at<uint8_t>(y, x) == 0, blocked) << x << "," << y;
    }
  EXPECT_GT(shadow, 200);
  EXPECT_GT(checked, 10000);
}

// Falloff: irradiance times cos(incidence) (d0 / r)^2, r the distance to the projector centre. Noise and blur
// off, so the mean pattern part of the image scales by the mean of that factor over the plane.
TEST(SpeckleSimulator, RadiometricFalloff) {
  SpeckleProjector proj(KinectIr(), kBaseline);
  Scene s;
  s.AddPlane({Eigen::Vector3d::UnitZ(), 2.0, 1.0});
  SpeckleRenderOptions o;
  o.electrons_per_dn = 0.0;
  o.blur_sigma = 0.0;
  o.ambient = 0.0;
  const cv::Mat flat = SimulateSpeckle(s, proj, Rigid3d(), o).ir;
  o.falloff = true;
  o.falloff_distance = 1.5;
  const cv::Mat dim = SimulateSpeckle(s, proj, Rigid3d(), o).ir;
  const cv::Rect roi(280, 200, 80, 80);  // near the axis: the factor varies by < 1 % here
  double factor = 0.0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const Eigen::Vector3d p = 2.0 * Eigen::Vector3d((x - 319.5) / 580.0, (y - 239.5) / 580.0, 1.0);
      const Eigen::Vector3d to = Eigen::Vector3d(kBaseline, 0, 0) - p;
      factor += (-to.z() / to.norm()) * std::pow(1.5 / to.norm(), 2);
    }
  factor /= roi.area();
  EXPECT_NEAR(cv::mean(dim(roi))[0] / cv::mean(flat(roi))[0], factor, 0.01);
}

TEST(SpeckleDecode, SignOfDecodedDisparity) {
  // A plane nearer than Z0 decodes to positive disparity and a farther one to negative, with the depth.
  SpeckleProjector proj(KinectIr(), kBaseline);
  const cv::Mat ref = SpeckleReference(proj, kZ0);
  for (double z : {0.7, 2.5}) {
    Scene s;
    s.AddPlane({Eigen::Vector3d::UnitZ(), z, 1.0});
    const SpeckleFrame f = SimulateSpeckle(s, proj, Rigid3d());
    cv::Mat disparity;
    const cv::Mat depth = DecodeSpeckle(f.ir, ref, Geometry(), SpeckleDecodeOptions(), &disparity);
    const double d = disparity.at<float>(240, 320);
    EXPECT_NEAR(d, SpeckleDisparityFromDepth(Geometry(), z), 0.2);
    EXPECT_EQ(d > 0, z < kZ0);
    EXPECT_NEAR(depth.at<float>(240, 320), z, 0.02 * z * z);
  }
}

TEST(SpeckleDecode, RejectsBadInput) {
  const cv::Mat a(480, 640, CV_8UC1, cv::Scalar(0)), b(480, 320, CV_8UC1, cv::Scalar(0)), c(480, 640, CV_32FC1);
  EXPECT_THROW(DecodeSpeckle(a, b, Geometry()), InvalidArgument);
  EXPECT_THROW(DecodeSpeckle(c, c, Geometry()), InvalidArgument);
  EXPECT_THROW(DecodeSpeckle(a, a, {580.0, 0.0, 1.0}), InvalidArgument);
  EXPECT_THROW(DecodeSpeckle(a, a, {580.0, 0.075, -1.0}), InvalidArgument);
  SpeckleDecodeOptions o;
  o.z_min = 2.0;
  o.z_max = 1.0;
  EXPECT_THROW(DecodeSpeckle(a, a, Geometry(), o), InvalidArgument);
}

// Burrus's fit as published: depth_m = 1.0 / (raw * -0.0030711016 + 3.3309495161).
double Published(int raw) { return 1.0 / (raw * -0.0030711016 + 3.3309495161); }

TEST(KinectRaw, MatchesPublishedFormulaAndRoundTrips) {
  for (int raw = 0; raw < 1084; ++raw) {
    EXPECT_NEAR(KinectRawToDepth(raw), Published(raw), 1e-12 * Published(raw)) << raw;
    EXPECT_EQ(DepthToKinectRaw(KinectRawToDepth(raw)), raw);
  }
  EXPECT_TRUE(std::isnan(KinectRawToDepth(2047)));
  EXPECT_TRUE(std::isnan(KinectRawToDepth(1090)));  // beyond infinity
  EXPECT_EQ(DepthToKinectRaw(std::nan("")), 2047);
  EXPECT_EQ(DepthToKinectRaw(0.0), 2047);
  EXPECT_NEAR(KinectRawToDepth(600), 0.6720, 1e-4);  // a worked example of the formula
  // Images.
  cv::Mat raw(2, 3, CV_16UC1);
  raw.at<uint16_t>(0, 0) = 500;
  raw.at<uint16_t>(0, 1) = 800;
  raw.at<uint16_t>(0, 2) = 1000;
  raw.at<uint16_t>(1, 0) = 2047;
  raw.at<uint16_t>(1, 1) = 4000;
  raw.at<uint16_t>(1, 2) = 0;
  const cv::Mat depth = KinectRawToDepth(raw);
  EXPECT_NEAR(depth.at<float>(0, 1), Published(800), 1e-6);
  EXPECT_TRUE(std::isnan(depth.at<float>(1, 0)));
  EXPECT_TRUE(std::isnan(depth.at<float>(1, 1)));
  const cv::Mat back = DepthToKinectRaw(depth);
  EXPECT_EQ(back.at<uint16_t>(0, 0), 500);
  EXPECT_EQ(back.at<uint16_t>(0, 2), 1000);
  EXPECT_EQ(back.at<uint16_t>(1, 0), 2047);
  EXPECT_EQ(back.at<uint16_t>(1, 2), 0);
}

TEST(KinectRaw, EighthPixelDisparityRelation) {
  // raw counts 1/8 px: raw = raw(Z0) - 8 d, and our law with f b = -1/(8 c1) gives the fit's depth.
  const KinectRawModel m;
  const StructuredLightGeometry g{m.focal_baseline(), 1.0, 1.2};  // f b carried by the focal, b = 1
  for (int raw : {300, 550, 800, 1000}) {
    const double d = KinectRawToSpeckleDisparity(raw, g.z0, m);
    EXPECT_NEAR(SpeckleDepthFromDisparity(g, d), Published(raw), 1e-9);
    EXPECT_NEAR(SpeckleDisparityToKinectRaw(d, g.z0, m), raw, 1e-9);
  }
  EXPECT_NEAR(KinectRawToSpeckleDisparity(808, g.z0, m) - KinectRawToSpeckleDisparity(800, g.z0, m), -1.0, 1e-12);
  EXPECT_NEAR(m.raw_at_infinity(), 1084.6, 0.1);
}

}  // namespace
}  // namespace stereorig
