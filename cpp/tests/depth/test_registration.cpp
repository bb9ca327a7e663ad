// Depth <-> colour registration on an analytic RGB-D scene: a rotated box in front of a wall, seen by two
// distorted cameras with a known color_from_depth. Ground truth is ray-cast with rays from cv::undistortPoints
// (independent of our unprojection) and projections by cv::projectPoints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "depth_test_cameras.h"
#include "hwy_test_targets.h"
#include "sanitizer_scale.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/registration.h"

namespace stereorig {
namespace {

constexpr double kWallZ = 2.0;

struct Scene {
  Eigen::Matrix3d box_R = RotationZ(6.0 * M_PI / 180.0);  // box_from_depth rotation (edges slanted in both images)
  Eigen::Vector3d centre{0.02, -0.01, 1.35};
  Eigen::Vector3d half{0.2, 0.2, 0.15};  // front face at Z = 1.2

  // First hit of origin + s * dir (s > 0) and whether it is the box; s = inf when nothing.
  double Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, bool* box) const {
    const Eigen::Vector3d lo = box_R.transpose() * (o - centre), ld = box_R.transpose() * dir;
    double t0 = 0, t1 = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double a = (-half[k] - lo[k]) / ld[k], b = (half[k] - lo[k]) / ld[k];
      t0 = std::max(t0, std::min(a, b));
      t1 = std::min(t1, std::max(a, b));
    }
    const double wall = dir.z() > 0 ? (kWallZ - o.z()) / dir.z() : INFINITY;
    *box = t0 <= t1 && t0 > 0 && t0 < wall;
    return *box ? t0 : wall;
  }
};

struct Rig {
  CameraModel depth_cam = depth_test::DepthCamera();
  CameraModel color_cam = depth_test::ColorCamera();
  Rigid3d color_from_depth{RotationZ(1.5 * M_PI / 180) * RotationX(0.4 * M_PI / 180) * RotationY(-0.6 * M_PI / 180),
                           Eigen::Vector3d(-0.025, 0.0015, 0.002)};
  Scene scene;
  int w = 640, h = 480;
  std::vector<float> depth;                   // depth camera, float metres
  std::vector<Eigen::Vector3d> depth_points;  // the surface point of each depth pixel (depth frame)
  std::vector<double> truth_z;                // colour camera: true Z (colour frame)
  std::vector<int>
      truth_class;  // 0 wall seen by the depth camera, 1 box, 2 wall hidden from it (occluded or outside its image)
  std::vector<Eigen::Vector3d> truth_points;  // depth frame

  Rig() {
    std::vector<cv::Point2d> px;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) px.emplace_back(u, v);
    const auto drays = depth_test::CvRays(depth_cam, px);
    depth.resize(px.size());
    depth_points.resize(px.size());
    for (std::size_t i = 0; i < px.size(); ++i) {
      bool box;
      const Eigen::Vector3d d(drays[i].x, drays[i].y, 1.0);
      const double s = scene.Hit(Eigen::Vector3d::Zero(), d, &box);
      depth[i] = static_cast<float>(s);
      depth_points[i] = s * d;
    }
    const auto crays = depth_test::CvRays(color_cam, px);
    const Rigid3d depth_from_color = color_from_depth.Inverse();
    truth_z.resize(px.size());
    truth_class.resize(px.size());
    truth_points.resize(px.size());
    for (std::size_t i = 0; i < px.size(); ++i) {
      bool box;
      const Eigen::Vector3d dir = depth_from_color.R * Eigen::Vector3d(crays[i].x, crays[i].y, 1.0);
      const double s = scene.Hit(depth_from_color.t, dir, &box);
      const Eigen::Vector3d p = depth_from_color.t + s * dir;
      truth_z[i] = s;
      truth_points[i] = p;
      bool box2;
      const double z_seen = scene.Hit(Eigen::Vector3d::Zero(), p / p.z(), &box2);
      truth_class[i] = box ? 1 : (std::abs(z_seen - p.z()) < 1e-7 ? 0 : 2);
    }
    // Wall outside the depth camera's image is hidden from it too.
    std::vector<cv::Point3d> pts;
    for (const auto& p : truth_points) pts.emplace_back(p.x(), p.y(), p.z());
    std::vector<cv::Point2d> uv;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), depth_test::Kmat(depth_cam),
                      depth_test::Dmat(depth_cam), uv);
    for (std::size_t i = 0; i < uv.size(); ++i) {
      const bool inside = uv[i].x > -0.5 && uv[i].y > -0.5 && uv[i].x < w - 0.5 && uv[i].y < h - 0.5;
      if (!inside && truth_class[i] == 0) truth_class[i] = 2;
    }
  }
  // Box in the colour image at continuous pixel (u, v)?
  bool ColorSeesBox(double u, double v) const {
    const auto r = depth_test::CvRays(color_cam, {cv::Point2d(u, v)});
    const Rigid3d depth_from_color = color_from_depth.Inverse();
    bool box;
    scene.Hit(depth_from_color.t, depth_from_color.R * Eigen::Vector3d(r[0].x, r[0].y, 1.0), &box);
    return box;
  }
};

const Rig& TheRig() {
  static const Rig rig;
  return rig;
}

// The truth class is the same over the 3x3 neighbourhood (the pixel is not on an edge).
bool Interior(const std::vector<int>& cls, int w, int h, int u, int v) {
  if (u < 1 || v < 1 || u >= w - 1 || v >= h - 1) return false;
  const int c = cls[v * w + u];
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du)
      if (cls[(v + dv) * w + u + du] != c) return false;
  return true;
}

TEST(Registration, DepthToColorEdgesValuesAndHoles) {
  const Rig& rig = TheRig();
  const DepthColorRegistration reg(rig.depth_cam, rig.color_cam, rig.color_from_depth);
  std::vector<float> out(rig.w * rig.h);
  reg.DepthToColor(DepthView::Float32(rig.depth.data(), rig.w, rig.h), out.data());

  int holes_checked = 0, values_checked = 0;
  for (int v = 0; v < rig.h; ++v) {
    for (int u = 0; u < rig.w; ++u) {
      const std::size_t i = v * rig.w + u;
      const float z = out[i];
      if (std::isfinite(z)) {
        // Never a surface that is not there: a wrong surface only on a true edge.
        const bool reg_box = z < 1.7f, true_box = rig.truth_class[i] == 1;
        if (reg_box != true_box) {
          EXPECT_FALSE(Interior(rig.truth_class, rig.w, rig.h, u, v)) << u << "," << v << " z=" << z;
          continue;
        }
        if (Interior(rig.truth_class, rig.w, rig.h, u, v)) {
          EXPECT_NEAR(z, rig.truth_z[i], 1e-3) << u << "," << v;
          ++values_checked;
        }
      } else if (rig.truth_class[i] == 2 && Interior(rig.truth_class, rig.w, rig.h, u, v)) {
        ++holes_checked;  // hidden from the depth camera: must stay a hole (it is: z is NaN)
      }
      if (rig.truth_class[i] == 2 && Interior(rig.truth_class, rig.w, rig.h, u, v)) {
        EXPECT_TRUE(std::isnan(z)) << "disocclusion filled at " << u << "," << v;
      }
      if (rig.truth_class[i] != 2 && Interior(rig.truth_class, rig.w, rig.h, u, v) && u > 20 && u < rig.w - 20 &&
          v > 20 && v < rig.h - 20) {
        EXPECT_TRUE(std::isfinite(z)) << "crack at " << u << "," << v;
      }
    }
  }
  EXPECT_GT(values_checked, 200000);
  EXPECT_GT(holes_checked, 500);  // the disocclusion band beside the box exists and stays empty

  // Silhouette: per row, the registered left/right box edges vs the true ones (bisection on the continuous row).
  std::vector<double> errors;
  for (int v = 0; v < rig.h; ++v) {
    int first = -1, last = -1;
    for (int u = 0; u < rig.w; ++u) {
      const float z = out[v * rig.w + u];
      if (std::isfinite(z) && z < 1.7f) {
        if (first < 0) first = u;
        last = u;
      }
    }
    if (first < 0 || !rig.ColorSeesBox(first + 3, v) || !rig.ColorSeesBox(last - 3, v)) continue;
    // Rows near the box's top / bottom edges cross slanted horizontal edges: skip 8 px there.
    if (!rig.ColorSeesBox(first + 3, v - 8) || !rig.ColorSeesBox(first + 3, v + 8) ||
        !rig.ColorSeesBox(last - 3, v - 8) || !rig.ColorSeesBox(last - 3, v + 8)) {
      continue;
    }
    for (int side = 0; side < 2; ++side) {
      double in = side == 0 ? first + 3 : last - 3, outside = side == 0 ? first - 4 : last + 4;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (in + outside);
        (rig.ColorSeesBox(mid, v) ? in : outside) = mid;
      }
      const double measured = side == 0 ? first - 0.5 : last + 0.5;
      errors.push_back(measured - in);
    }
  }
  ASSERT_GT(errors.size(), 200u);
  double sum = 0, sq = 0, worst = 0;
  for (double e : errors) sum += e, sq += e * e, worst = std::max(worst, std::abs(e));
  const double mean = sum / errors.size(), rms = std::sqrt(sq / errors.size());
  std::printf("silhouette edges, %zu row crossings: mean %+.3f px, rms %.3f px, max %.3f px\n", errors.size(), mean,
              rms, worst);
  // Pixel-quantized edges (a depth-pixel footprint, then a colour-pixel decision): each row within about a pixel,
  // the edge itself (averaged over rows) within a small fraction of one.
  EXPECT_LT(std::abs(mean), 0.2) << "mean " << mean << " rms " << rms << " max " << worst;
  EXPECT_LT(rms, 0.5) << "mean " << mean << " rms " << rms << " max " << worst;
  EXPECT_LT(worst, 1.1) << "mean " << mean << " rms " << rms << " max " << worst;
}

TEST(Registration, Uint16MillimetresGiveTheSameImage) {
  const Rig& rig = TheRig();
  const DepthColorRegistration reg(rig.depth_cam, rig.color_cam, rig.color_from_depth);
  std::vector<std::uint16_t> mm(rig.depth.size());
  for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = static_cast<std::uint16_t>(std::lround(rig.depth[i] * 1000.0));
  std::vector<float> a(rig.w * rig.h), b(rig.w * rig.h);
  reg.DepthToColor(DepthView::Float32(rig.depth.data(), rig.w, rig.h), a.data());
  reg.DepthToColor(DepthView::Uint16(mm.data(), rig.w, rig.h), b.data());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isfinite(a[i]) != std::isfinite(b[i])) {
      ++differ;
    } else if (std::isfinite(a[i])) {
      EXPECT_NEAR(a[i], b[i], 6e-4);
    }
  }
  EXPECT_LT(differ, a.size() / 200);
  EXPECT_THROW(reg.DepthToColor(DepthView::Uint16(mm.data(), 320, 240), a.data()), InvalidArgument);
}

// A smooth texture on the scene's surfaces, by surface point (depth frame).
cv::Vec3b Texture(const Eigen::Vector3d& p, bool box) {
  return cv::Vec3b(static_cast<uchar>(128 + 100 * std::sin(8 * p.x())),
                   static_cast<uchar>(128 + 100 * std::sin(8 * p.y())), box ? 200 : 50);
}

TEST(Registration, ColorToDepthOnlyWhereTheColourCameraSeesTheSurface) {
  const Rig& rig = TheRig();
  const DepthColorRegistration reg(rig.depth_cam, rig.color_cam, rig.color_from_depth);
  cv::Mat color(rig.h, rig.w, CV_8UC3);
  for (int v = 0; v < rig.h; ++v)
    for (int u = 0; u < rig.w; ++u)
      color.at<cv::Vec3b>(v, u) = Texture(rig.truth_points[v * rig.w + u], rig.truth_class[v * rig.w + u] == 1);
  std::vector<std::uint8_t> out(rig.w * rig.h * 3), valid(rig.w * rig.h);
  reg.ColorToDepth(DepthView::Float32(rig.depth.data(), rig.w, rig.h),
                   ColorView{color.data, rig.w, rig.h, 3, color.step[0]}, out.data(), valid.data());

  // Truth per depth pixel: does the colour camera see this surface point (inside its image, not occluded)?
  const Rigid3d depth_from_color = rig.color_from_depth.Inverse();
  std::vector<cv::Point3d> pc;
  for (const auto& p : rig.depth_points) {
    const Eigen::Vector3d q = rig.color_from_depth * p;
    pc.emplace_back(q.x(), q.y(), q.z());
  }
  std::vector<cv::Point2d> uv;
  cv::projectPoints(pc, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), depth_test::Kmat(rig.color_cam),
                    depth_test::Dmat(rig.color_cam), uv);
  std::vector<int> seen(rig.depth_points.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const Eigen::Vector3d& p = rig.depth_points[i];
    bool box;
    const Eigen::Vector3d dir = p - depth_from_color.t;
    const double s = rig.scene.Hit(depth_from_color.t, dir, &box);
    const bool inside = uv[i].x > 1 && uv[i].y > 1 && uv[i].x < rig.w - 2 && uv[i].y < rig.h - 2;
    const bool outside = uv[i].x < -2 || uv[i].y < -2 || uv[i].x > rig.w + 1 || uv[i].y > rig.h + 1;
    const bool occluded = std::abs(s - 1.0) > 1e-7;
    seen[i] = occluded || outside ? 0 : (inside ? 1 : -1);  // -1: on the image border, either is right
  }
  int checked_seen = 0, checked_hidden = 0;
  for (int v = 0; v < rig.h; ++v) {
    for (int u = 0; u < rig.w; ++u) {
      const std::size_t i = v * rig.w + u;
      if (!Interior(seen, rig.w, rig.h, u, v) || seen[i] < 0) continue;
      // Also skip samples next to a depth edge (their colour neighbours straddle the silhouette).
      bool near_edge = false;
      for (int dv = -2; dv <= 2 && !near_edge; ++dv)
        for (int du = -2; du <= 2; ++du) {
          const int uu = std::clamp(u + du, 0, rig.w - 1), vv = std::clamp(v + dv, 0, rig.h - 1);
          if (std::abs(rig.depth[vv * rig.w + uu] - rig.depth[i]) > 0.1f) near_edge = true;
        }
      if (near_edge) continue;
      if (seen[i]) {
        ++checked_seen;
        ASSERT_EQ(valid[i], 1) << u << "," << v;
        const cv::Vec3b want = Texture(rig.depth_points[i], rig.depth[i] < 1.7f);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[3 * i + c], want[c], 3) << u << "," << v << " channel " << c;
      } else {
        ++checked_hidden;
        EXPECT_EQ(valid[i], 0) << "occluded sample coloured at " << u << "," << v;
        EXPECT_EQ(out[3 * i], 0);
      }
    }
  }
  EXPECT_GT(checked_seen, 200000);
  EXPECT_GT(checked_hidden, 150);  // the wall behind the box, hidden from the colour camera (a ~4 px band)
}

TEST(Registration, RejectsBadArguments) {
  const Rig& rig = TheRig();
  Rigid3d bad = rig.color_from_depth;
  bad.R(0, 0) = 2.0;
  EXPECT_THROW(DepthColorRegistration(rig.depth_cam, rig.color_cam, bad), InvalidArgument);
  RegistrationOptions o;
  o.occlusion_tolerance = -1;
  EXPECT_THROW(DepthColorRegistration(rig.depth_cam, rig.color_cam, rig.color_from_depth, o), InvalidArgument);
  const DepthColorRegistration reg(rig.depth_cam, rig.color_cam, rig.color_from_depth);
  std::vector<std::uint8_t> color(10 * 10 * 3), out(rig.w * rig.h * 3);
  EXPECT_THROW(reg.ColorToDepth(DepthView::Float32(rig.depth.data(), rig.w, rig.h),
                                ColorView{color.data(), 10, 10, 3, 30}, out.data(), nullptr),
               InvalidArgument);
}

// Enough random bytes for a colour image of up to 4 channels (1 and 3 channels use its first rows).
std::vector<std::uint8_t> RandomBytes(std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> bytes(count);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  return bytes;
}

// ColorToDepth's row pipeline (each row sampled a fixed number of rows after its splat) gives the bytes of two
// full passes: on the rig; on one whose colour camera sits 20 cm lower, where the box's parallax (about 35
// colour rows against the wall) reaches rows already sampled, so the frame must fall back to two passes (and
// the next frame starts there); and on a colour camera rolled a quarter turn (depth rows become columns).
TEST(Registration, ColorToDepthRowPipelineGivesTheBytesOfTwoPasses) {
  const Rig& rig = TheRig();
  const std::vector<std::uint8_t> color = RandomBytes(static_cast<std::size_t>(rig.w) * rig.h * 4, 5);
  std::vector<std::uint16_t> mm(rig.depth.size());
  for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = static_cast<std::uint16_t>(std::lround(rig.depth[i] * 1000.0));
  const std::vector<Rigid3d> poses = {rig.color_from_depth,
                                      {rig.color_from_depth.R, Eigen::Vector3d(-0.025, -0.2, 0.002)},
                                      {RotationZ(M_PI / 2) * rig.color_from_depth.R, rig.color_from_depth.t}};
  RegistrationOptions two_passes;
  two_passes.row_pipeline = false;
  const std::size_t n = rig.depth.size();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const DepthColorRegistration piped(rig.depth_cam, rig.color_cam, poses[k]);
    const DepthColorRegistration passes(rig.depth_cam, rig.color_cam, poses[k], two_passes);
    for (int channels : {1, 3, 4}) {
      for (bool u16 : {false, true}) {
        // A second frame checks the state one frame leaves for the next; under the sanitizers for one pose.
        const int frames = test_support::kSanitizerBuild && k > 0 ? 1 : 2;
        for (int frame = 0; frame < frames; ++frame) {
          const DepthView dv =
              u16 ? DepthView::Uint16(mm.data(), rig.w, rig.h) : DepthView::Float32(rig.depth.data(), rig.w, rig.h);
          const ColorView cv{color.data(), rig.w, rig.h, channels, static_cast<std::size_t>(rig.w) * channels};
          std::vector<std::uint8_t> out_a(n * channels, 0xAB), valid_a(n, 0xAB), out_b(n * channels, 0xCD),
              valid_b(n, 0xCD);
          const std::size_t a = piped.ColorToDepth(dv, cv, out_a.data(), valid_a.data());
          const std::size_t b = passes.ColorToDepth(dv, cv, out_b.data(), valid_b.data());
          const std::string where = "pose " + std::to_string(k) + " channels " + std::to_string(channels) +
                                    (u16 ? " uint16" : " float") + " frame " + std::to_string(frame);
          EXPECT_GT(b, n / 4) << where;
          EXPECT_EQ(a, b) << where;
          EXPECT_TRUE(out_a == out_b) << where;
          EXPECT_TRUE(valid_a == valid_b) << where;
        }
      }
    }
  }
}

// Every CPU gives the same bytes: ColorToDepth on each Highway target this CPU has, including the portable
// scalar one, which leaves every sample to the general path (registration.cpp's SampleOne) instead of the SIMD
// kernel: the two share their arithmetic for samples inside a surface.
TEST(Registration, ColorToDepthGivesTheSameBytesOnEveryHighwayTarget) {
  const Rig& rig = TheRig();
  const DepthColorRegistration reg(rig.depth_cam, rig.color_cam, rig.color_from_depth);
  const std::vector<std::uint8_t> color = RandomBytes(static_cast<std::size_t>(rig.w) * rig.h * 4, 9);
  const std::size_t n = rig.depth.size();
  const auto targets = test_support::HighwayTargetsOfThisCpu();
  ASSERT_GE(targets.size(), 2u);
  for (int channels : {1, 3, 4}) {
    const ColorView cv{color.data(), rig.w, rig.h, channels, static_cast<std::size_t>(rig.w) * channels};
    const DepthView dv = DepthView::Float32(rig.depth.data(), rig.w, rig.h);
    std::vector<std::uint8_t> want(n * channels), want_valid(n);
    const std::size_t want_count = reg.ColorToDepth(dv, cv, want.data(), want_valid.data());
    EXPECT_GT(want_count, n / 2);
    for (std::int64_t target : targets) {
      hwy::SetSupportedTargetsForTest(target);
      std::vector<std::uint8_t> out(n * channels, 0xAB), valid(n, 0xAB);
      const std::size_t count = reg.ColorToDepth(dv, cv, out.data(), valid.data());
      const std::string where = std::string(hwy::TargetName(target)) + " channels " + std::to_string(channels);
      EXPECT_EQ(count, want_count) << where;
      EXPECT_TRUE(out == want) << where;
      EXPECT_TRUE(valid == want_valid) << where;
    }
    hwy::SetSupportedTargetsForTest(0);
  }
}

}  // namespace
}  // namespace stereorig
