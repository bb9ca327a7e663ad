#pragma once
// Shared scenes and scoring for the structured-light tests and benchmark: Kinect-like rig, tilted planes at
// a distance, a box scene, and the decoded-depth error against the ray caster's ground truth.
#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "stereorig/depth/speckle_simulator.h"
#include "stereorig/depth/structured_light.h"

namespace stereorig::speckle_test {

inline CameraModel KinectIr() { return CameraModel(ModelId::kPinhole, 640, 480, {580.0, 580.0, 319.5, 239.5}); }
constexpr double kBaseline = 0.075;
constexpr double kZ0 = 1.0;

inline StructuredLightGeometry Geometry() { return {580.0, kBaseline, kZ0}; }

// A plane through (0, 0, z) tilted by yaw_deg about y and pitch_deg about x: its disparity varies across the
// image, so every sub-pixel phase is sampled (a fronto-parallel plane has a single disparity everywhere).
inline Scene TiltedPlane(double z, double yaw_deg = 20.0, double pitch_deg = 10.0) {
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ());
  Scene s;
  s.AddPlane({n, n.z() * z, 0.9});
  return s;
}

// A wall at z_wall, an axis-aligned box and a posed (rotated) box in front of it: occlusions, shadows, slants.
inline Scene BoxScene(double z_wall = 3.0) {
  Scene s;
  s.AddPlane({Eigen::Vector3d::UnitZ(), z_wall, 0.8});
  SceneBox a;
  a.world_from_box.t = Eigen::Vector3d(-0.35, 0.1, z_wall - 1.2);
  a.size = Eigen::Vector3d(0.4, 0.5, 0.4);
  s.AddBox(a);
  SceneBox b;
  b.world_from_box.R =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  b.world_from_box.t = Eigen::Vector3d(0.45, -0.15, z_wall - 0.6);
  b.size = Eigen::Vector3d(0.45, 0.35, 0.5);
  b.albedo = 0.7;
  s.AddBox(b);
  return s;
}

// Pixels the pattern reaches and whose pattern the reference image holds: lit by the projector (no shadow),
// with the matching reference column x - d inside the image, at a depth inside the decoder's range.
// Density is measured on these.
inline cv::Mat Reachable(const SpeckleFrame& f, const StructuredLightGeometry& g, double z_min = 0.5,
                         double z_max = 5.0) {
  cv::Mat m = cv::Mat::zeros(f.depth.size(), CV_8UC1);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const float z = f.depth.at<float>(y, x);
      if (!(z >= z_min && z <= z_max) || !f.lit.at<uint8_t>(y, x)) continue;
      const double xr = x - SpeckleDisparityFromDepth(g, z);
      if (xr >= 0.0 && xr <= m.cols - 1.0) m.at<uint8_t>(y, x) = 255;
    }
  return m;
}

// 255 within `radius` px of a depth discontinuity of the ground truth (local max - min depth > rel * Z) or of a
// shadow edge: the band where a window matcher's support straddles two surfaces or lit and unlit parts.
inline cv::Mat EdgeBand(const SpeckleFrame& f, int radius = 5, double rel = 0.03) {
  cv::Mat z = f.depth.clone();
  cv::patchNaNs(z, 0.0);
  cv::Mat hi, lo;
  const cv::Mat k = cv::Mat::ones(2 * radius + 1, 2 * radius + 1, CV_8U);
  cv::dilate(z, hi, k);
  cv::erode(z, lo, k);
  cv::Mat lit_hi, lit_lo;
  cv::dilate(f.lit, lit_hi, k);
  cv::erode(f.lit, lit_lo, k);
  cv::Mat band = (hi - lo) > rel * z;
  band |= lit_hi != lit_lo;
  return band;
}

struct DepthScore {
  double rms = 0.0;             // RMS of decoded - true depth over reachable decoded pixels, metres
  double model_sigma = 0.0;     // RMS over the same pixels of Z^2 sigma_d / (f b)
  double disparity_rms = 0.0;   // RMS disparity error (px) over the same pixels
  double density = 0.0;         // decoded fraction of the reachable pixels
  double false_fraction = 0.0;  // decoded pixels that are not reachable, over all decoded
  int reachable = 0;
};

// Scores over the reachable pixels, minus `exclude` (255 = left out) when given.
inline DepthScore Score(const cv::Mat& depth, const SpeckleFrame& f, const StructuredLightGeometry& g, double sigma_d,
                        const cv::Mat& exclude = cv::Mat()) {
  cv::Mat reach = Reachable(f, g);
  if (!exclude.empty()) reach &= ~exclude;
  DepthScore s;
  double se = 0.0, sm = 0.0, sd = 0.0;
  int decoded = 0, outside = 0, all_decoded = 0;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float z = depth.at<float>(y, x);
      const bool ok = std::isfinite(z);
      all_decoded += ok;
      if (!reach.at<uint8_t>(y, x)) {
        outside += ok;
        continue;
      }
      ++s.reachable;
      if (!ok) continue;
      ++decoded;
      const double zt = f.depth.at<float>(y, x);
      se += (z - zt) * (z - zt);
      const double m = zt * zt * sigma_d / (g.focal * g.baseline);
      sm += m * m;
      const double dd = SpeckleDisparityFromDepth(g, z) - SpeckleDisparityFromDepth(g, zt);
      sd += dd * dd;
    }
  s.rms = decoded ? std::sqrt(se / decoded) : NAN;
  s.model_sigma = decoded ? std::sqrt(sm / decoded) : NAN;
  s.disparity_rms = decoded ? std::sqrt(sd / decoded) : NAN;
  s.density = s.reachable ? static_cast<double>(decoded) / s.reachable : 0.0;
  s.false_fraction = all_decoded ? static_cast<double>(outside) / all_decoded : 0.0;
  return s;
}

}  // namespace stereorig::speckle_test
