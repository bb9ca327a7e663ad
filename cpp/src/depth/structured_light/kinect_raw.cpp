// Kinect v1 raw 11-bit disparity <-> depth (the 1 / (c1 raw + c0) fit) and <-> our reference disparity.
#include <cmath>
#include <limits>

#include "stereorig/core/error.h"
#include "stereorig/depth/structured_light.h"

namespace stereorig {
namespace {

void CheckModel(const KinectRawModel& m) {
  Require(std::isfinite(m.c1) && m.c1 < 0.0, "c1", "expected a negative slope (depth grows with raw)");
  Require(std::isfinite(m.c0) && m.c0 > 0.0, "c0", "expected a positive intercept");
}

}  // namespace

double KinectRawToDepth(double raw, const KinectRawModel& m) {
  CheckModel(m);
  const double inv = m.c1 * raw + m.c0;
  if (!(raw >= 0.0 && raw < KinectRawModel::kInvalid && inv > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return 1.0 / inv;
}

int DepthToKinectRaw(double z, const KinectRawModel& m) {
  CheckModel(m);
  if (!(std::isfinite(z) && z > 0.0)) return KinectRawModel::kInvalid;
  const double raw = std::round((1.0 / z - m.c0) / m.c1);
  return raw >= 0.0 && raw < KinectRawModel::kInvalid ? static_cast<int>(raw) : KinectRawModel::kInvalid;
}

cv::Mat KinectRawToDepth(const cv::Mat& raw, const KinectRawModel& m) {
  CheckModel(m);
  Require(raw.type() == CV_16UC1, "raw", "expected a CV_16UC1 (uint16) raw disparity image");
  // 2048 entries: the raw values are 11-bit, anything above is invalid too.
  float table[KinectRawModel::kInvalid + 1];
  for (int r = 0; r <= KinectRawModel::kInvalid; ++r) table[r] = static_cast<float>(KinectRawToDepth(r, m));
  cv::Mat depth(raw.size(), CV_32FC1);
  for (int y = 0; y < raw.rows; ++y) {
    const uint16_t* in = raw.ptr<uint16_t>(y);
    float* out = depth.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x)
      out[x] = table[in[x] < KinectRawModel::kInvalid ? in[x] : KinectRawModel::kInvalid];
  }
  return depth;
}

cv::Mat DepthToKinectRaw(const cv::Mat& depth, const KinectRawModel& m) {
  CheckModel(m);
  Require(depth.type() == CV_32FC1, "depth", "expected a CV_32FC1 (float32 metres) depth image");
  cv::Mat raw(depth.size(), CV_16UC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* in = depth.ptr<float>(y);
    uint16_t* out = raw.ptr<uint16_t>(y);
    for (int x = 0; x < depth.cols; ++x) out[x] = static_cast<uint16_t>(DepthToKinectRaw(in[x], m));
  }
  return raw;
}

double KinectRawToSpeckleDisparity(double raw, double z0, const KinectRawModel& m) {
  CheckModel(m);
  Require(std::isfinite(z0) && z0 > 0.0, "z0", "expected a positive reference distance in metres");
  const double raw0 = (1.0 / z0 - m.c0) / m.c1;
  return (raw0 - raw) / 8.0;
}

double SpeckleDisparityToKinectRaw(double d, double z0, const KinectRawModel& m) {
  CheckModel(m);
  Require(std::isfinite(z0) && z0 > 0.0, "z0", "expected a positive reference distance in metres");
  const double raw0 = (1.0 / z0 - m.c0) / m.c1;
  return raw0 - 8.0 * d;
}

}  // namespace stereorig
