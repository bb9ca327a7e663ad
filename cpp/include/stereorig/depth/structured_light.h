#pragma once
// Structured-light depth (the Kinect / PrimeSense principle): the projector is a virtual camera whose
// "image" is the reference image, the pattern as the IR camera sees it on a fronto-parallel plane at Z0.
//
// Sign convention. IR camera at the origin, projector at +b along the IR camera's x axis (b > 0; a negative b
// puts it on the -x side), parallel axes, same focal length f in pixels. A pattern dot seen at reference
// column x_ref is seen at IR column x on a surface at depth Z, with
//     d = x - x_ref = f b (1/Z - 1/Z0),   i.e.   1/Z = 1/Z0 + d / (f b).
// So d > 0 for surfaces nearer than Z0, d < 0 beyond it. This is our matchers' convention with the IR image
// as the left image and the reference as the right one (left x matches right x - d).
//
// The decoder assumes an undistorted (pinhole) IR image whose rows are the projector's rows; undistort first
// otherwise. Depth output: CV_32FC1 metres, NaN where the pattern is not matched (projector shadows, low
// texture, failed uniqueness / left-right checks, outside [z_min, z_max]).
#include <memory>
#include <opencv2/core.hpp>

#include "stereorig/stereo/sgm.h"

namespace stereorig {

struct StructuredLightGeometry {
  double focal = 580.0;     // pixels (Kinect VGA)
  double baseline = 0.075;  // metres, signed: projector position along the IR camera's +x
  double z0 = 1.0;          // distance of the reference plane, metres
};

// d = f b (1/Z - 1/Z0); Z must be > 0.
double SpeckleDisparityFromDepth(const StructuredLightGeometry& geometry, double z);
// Z = 1 / (1/Z0 + d/(f b)); NaN when that is not a positive finite depth.
double SpeckleDepthFromDisparity(const StructuredLightGeometry& geometry, double d);
// The integer disparity search range [min_disparity, min_disparity + num_disparities) holding the
// disparities of every depth in [z_min, z_max] (0 < z_min < z_max, z_max may be +inf), with a 1-pixel margin.
void SpeckleDisparityRange(const StructuredLightGeometry& geometry, double z_min, double z_max, int* min_disparity,
                           int* num_disparities);
// Depth (CV_32FC1, metres) from a CV_32FC1 disparity (NaN = none); NaN outside [z_min, z_max].
cv::Mat SpeckleDepthFromDisparity(const cv::Mat& disparity, const StructuredLightGeometry& geometry, double z_min,
                                  double z_max);

enum class SpeckleMatcher { kBlock, kSGM };

// The matchers' own options, except min_disparity / num_disparities (from the depth range) and fill
// (always off: a decoded depth has holes where the pattern is not matched).
struct SpeckleDecodeOptions {
  SpeckleMatcher method = SpeckleMatcher::kBlock;
  double z_min = 0.5;
  double z_max = 5.0;
  // Local contrast normalization of both images before matching, (I - mean) / (std + normalize_eps) over
  // normalize_window x normalize_window (odd, 3..181; 0 = off): makes the match insensitive to albedo, falloff and
  // ambient light, which differ between the scene and the reference plane. normalize_eps in 8-bit DN.
  int normalize_window = 15;
  double normalize_eps = 2.0;
  StereoBlockOptions block = DefaultBlock();
  StereoSGMOptions sgm = DefaultSGM();

  static StereoBlockOptions DefaultBlock();
  static StereoSGMOptions DefaultSGM();
};

// Decodes a stream of IR frames against one reference (the matcher and its buffers are built once).
class SpeckleDecoder {
 public:
  SpeckleDecoder(const StructuredLightGeometry& geometry, const SpeckleDecodeOptions& options = SpeckleDecodeOptions());
  const StructuredLightGeometry& geometry() const { return geometry_; }
  const SpeckleDecodeOptions& options() const { return options_; }
  int min_disparity() const { return min_disparity_; }
  int num_disparities() const { return num_disparities_; }
  // ir, reference: CV_8UC1 or CV_16UC1 of one size and type. Returns depth (CV_32FC1 m, NaN = none); the
  // disparity against the reference (CV_32FC1 px, NaN = none) too when asked.
  cv::Mat Decode(const cv::Mat& ir, const cv::Mat& reference, cv::Mat* disparity = nullptr) const;

 private:
  StructuredLightGeometry geometry_;
  SpeckleDecodeOptions options_;
  int min_disparity_ = 0, num_disparities_ = 1;
  std::shared_ptr<StereoSGM> sgm_;
  std::shared_ptr<StereoBlockMatcher> block_;
  // The last reference image and its contrast-normalized form (shared by copies; Decode may run on several
  // threads at once).
  struct ReferenceCache;
  std::shared_ptr<ReferenceCache> reference_cache_;
  cv::Mat NormalizedReference(const cv::Mat& reference, double eps) const;
  // The matcher's num_threads option (0 = one per hardware thread), which the normalization uses too.
  int MatcherThreads() const;
};

// One-off decoding (builds a SpeckleDecoder).
cv::Mat DecodeSpeckle(const cv::Mat& ir, const cv::Mat& reference, const StructuredLightGeometry& geometry,
                      const SpeckleDecodeOptions& options = SpeckleDecodeOptions(), cv::Mat* disparity = nullptr);

// ---- Kinect v1 raw 11-bit disparity ----------------------------------------------------------------
// The widely used fit of Nicolas Burrus (Kinect calibration notes, 2011; also in ROS's openni_kinect
// documentation): Z [m] = 1 / (c1 * raw + c0), c1 = -0.0030711016, c0 = 3.3309495161, raw 2047 = no value.
// It is the triangulation law Z = 8 f b / (doff - raw) of ROS's kinect_calibration/technical page
// (Konolige and Mihelich): raw counts 1/8 pixel of disparity, with f b = -1 / (8 c1) (about 40.7 px m) and
// doff = -c0 / c1 (about 1084.6, the raw value of a point at infinity). Valid raw: 0 .. doff.
struct KinectRawModel {
  double c1 = -0.0030711016;
  double c0 = 3.3309495161;
  static constexpr int kInvalid = 2047;
  double focal_baseline() const { return -1.0 / (8.0 * c1); }  // f b in px * m
  double raw_at_infinity() const { return -c0 / c1; }
};

// NaN for raw = 2047, raw < 0 or raw at or beyond doff (no positive depth).
double KinectRawToDepth(double raw, const KinectRawModel& model = KinectRawModel());
// round((1/Z - c0) / c1), or 2047 when Z is not finite and > 0 or the value falls outside 0..2046.
int DepthToKinectRaw(double z, const KinectRawModel& model = KinectRawModel());
// Images: CV_16UC1 raw -> CV_32FC1 metres (NaN = none); CV_32FC1 metres (NaN or 0 = none) -> CV_16UC1 raw.
cv::Mat KinectRawToDepth(const cv::Mat& raw, const KinectRawModel& model = KinectRawModel());
cv::Mat DepthToKinectRaw(const cv::Mat& depth, const KinectRawModel& model = KinectRawModel());
// Our disparity against a reference at z0 (pixels) and the raw value: raw = raw(z0) - 8 d, where
// raw(z0) = (1/z0 - c0) / c1 unrounded, for the geometry f b = model.focal_baseline().
double KinectRawToSpeckleDisparity(double raw, double z0, const KinectRawModel& model = KinectRawModel());
double SpeckleDisparityToKinectRaw(double d, double z0, const KinectRawModel& model = KinectRawModel());

}  // namespace stereorig
