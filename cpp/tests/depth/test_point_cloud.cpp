// Depth to points, normals and the PLY/PCD writers, against OpenCV's undistortPoints / projectPoints and an
// analytic plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "depth_test_cameras.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/point_cloud.h"
#include "stereorig/depth/point_cloud_io.h"

namespace stereorig {
namespace {

TEST(DepthRayTable, MatchesCvUndistortPointsAtEveryPixel) {
  const CameraModel cam = depth_test::DepthCamera();
  const DepthRayTable table(cam);
  EXPECT_EQ(table.num_invalid(), 0u);
  std::vector<cv::Point2d> px;
  for (int v = 0; v < cam.height(); ++v)
    for (int u = 0; u < cam.width(); ++u) px.emplace_back(u, v);
  const std::vector<cv::Point2d> rays = depth_test::CvRays(cam, px);
  double worst = 0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    worst = std::max({worst, std::abs(table.x()[i] - rays[i].x), std::abs(table.y()[i] - rays[i].y)});
  }
  EXPECT_LT(worst, 2e-6);  // float storage of |x| < 1: ~1e-7; OpenCV's fixed point ~1e-9 converged
}

TEST(DepthToPoints, ProjectBackOntoPixelCentresWithTheirDepth) {
  const CameraModel cam = depth_test::DepthCamera();
  const DepthRayTable table(cam);
  const int w = cam.width(), h = cam.height();
  std::vector<std::uint16_t> mm(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      mm[v * w + u] = static_cast<std::uint16_t>((u * 7 + v * 13) % 4000 + (u % 17 == 0 ? 0 : 500));
  mm[0] = 0;  // no value
  std::vector<float> cloud(mm.size() * 3);
  const std::size_t valid = DepthToOrganizedPoints(table, DepthView::Uint16(mm.data(), w, h), cloud.data());
  std::size_t expected = 0;
  for (auto z : mm) expected += z != 0;
  EXPECT_EQ(valid, expected);
  std::vector<cv::Point3d> pts;
  std::vector<int> where;
  for (std::size_t i = 0; i < mm.size(); ++i) {
    if (mm[i] == 0) {
      EXPECT_TRUE(std::isnan(cloud[3 * i + 2]));
      continue;
    }
    EXPECT_NEAR(cloud[3 * i + 2], mm[i] * 0.001, 1e-6);
    pts.emplace_back(cloud[3 * i], cloud[3 * i + 1], cloud[3 * i + 2]);
    where.push_back(static_cast<int>(i));
  }
  std::vector<cv::Point2d> back;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), depth_test::Kmat(cam), depth_test::Dmat(cam), back);
  double worst = 0;
  for (std::size_t k = 0; k < back.size(); ++k) {
    worst = std::max({worst, std::abs(back[k].x - where[k] % w), std::abs(back[k].y - where[k] / w)});
  }
  EXPECT_LT(worst, 2e-3);
}

TEST(DepthToPoints, FloatMetresRangeAndBadInput) {
  const CameraModel cam = depth_test::DepthCamera();
  const DepthRayTable table(cam);
  std::vector<float> z(640 * 480, 2.0f);
  z[1] = NAN, z[2] = 0.0f, z[3] = -1.0f, z[4] = 0.4f, z[5] = 9.0f;
  std::vector<float> cloud(z.size() * 3);
  const std::size_t valid =
      DepthToOrganizedPoints(table, DepthView::Float32(z.data(), 640, 480), cloud.data(), DepthRange{0.5, 8.0});
  EXPECT_EQ(valid, z.size() - 5);
  for (int i = 1; i <= 5; ++i) EXPECT_TRUE(std::isnan(cloud[3 * i])) << i;
  EXPECT_FLOAT_EQ(cloud[2], 2.0f);
  EXPECT_THROW(DepthToOrganizedPoints(table, DepthView::Float32(z.data(), 320, 480), cloud.data()), InvalidArgument);
  EXPECT_THROW(DepthToOrganizedPoints(table, DepthView::Float32(nullptr, 640, 480), cloud.data()), InvalidArgument);
}

// A tilted plane n . X = d seen by a pinhole camera: depth by exact ray-plane intersection.
TEST(OrganizedNormals, TiltedPlanesGiveTheirNormalTowardsTheCamera) {
  Eigen::Matrix3d K;
  K << 500, 0, 160, 0, 500, 120, 0, 0, 1;
  const CameraModel cam = CameraModel::FromK(ModelId::kPinhole, K, {}, 320, 240);
  const DepthRayTable table(cam);
  const Eigen::Vector3d n_left = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
  const Eigen::Vector3d n_right = Eigen::Vector3d(-0.5, 0.1, -1.0).normalized();
  std::vector<float> z(320 * 240);
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      const Eigen::Vector3d ray((u - 160) / 500.0, (v - 120) / 500.0, 1.0);
      const bool left = u < 160;
      const Eigen::Vector3d& n = left ? n_left : n_right;
      const double d = left ? -1.5 : -2.5;  // n . X = d, Z > 0
      z[v * 320 + u] = static_cast<float>(d / n.dot(ray));
    }
  }
  std::vector<float> cloud(z.size() * 3), normals(z.size() * 3);
  DepthToOrganizedPoints(table, DepthView::Float32(z.data(), 320, 240), cloud.data());
  EXPECT_EQ(OrganizedNormals(cloud.data(), 320, 240, normals.data()), z.size());
  double worst = 0;
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      const std::size_t i = v * 320 + u;
      const Eigen::Vector3d got(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
      const Eigen::Vector3d want = u < 160 ? n_left : n_right;  // both face the camera already (n_z < 0)
      worst = std::max(worst, (got - want).norm());
    }
  }
  EXPECT_LT(worst, 2e-3);  // float points; the jump at u = 160 must not bend the normals beside it
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(PointCloudFiles, BinaryPlyAndPcdHoldTheExactValues) {
  const float xyz[] = {1.5f, -2.25f, 3.0f, NAN, 0.0f, 1.0f, 0.1f, 0.2f, 0.3f};
  const std::uint8_t rgb[] = {255, 0, 7, 1, 2, 3, 10, 20, 30};
  const float nrm[] = {0, 0, -1, 0, 0, -1, 0.6f, 0, -0.8f};
  PointCloudView v{xyz, rgb, nrm, 3, 1};
  const std::string dir = testing::TempDir();
  const std::string ply = dir + "/cloud.ply", pcd = dir + "/cloud.pcd";
  EXPECT_EQ(WritePly(ply, v, CloudEncoding::kBinary), 2u);
  const std::string text = ReadFile(ply);
  const std::size_t end = text.find("end_header\n") + 11;
  ASSERT_EQ(text.size() - end, 2u * 27u);
  float f[3];
  std::memcpy(f, text.data() + end + 27 + 15, 12);  // second kept point (index 2), normals after xyz + rgb
  EXPECT_EQ(f[0], 0.6f);
  EXPECT_EQ(f[2], -0.8f);
  EXPECT_EQ(static_cast<unsigned char>(text[end + 12]), 255);
  EXPECT_EQ(WritePcd(pcd, v, CloudEncoding::kAscii), 2u);
  const std::string p = ReadFile(pcd);
  EXPECT_NE(p.find("FIELDS x y z rgb normal_x normal_y normal_z\n"), std::string::npos);
  EXPECT_NE(p.find("\n1.5 -2.25 3 16711687 0 0 -1\n"), std::string::npos) << p;  // 0xFF0007
  EXPECT_THROW(WritePly("/nonexistent-dir/x.ply", v, CloudEncoding::kAscii), DeviceError);
}

}  // namespace
}  // namespace stereorig
