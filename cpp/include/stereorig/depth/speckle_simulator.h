#pragma once
// A Kinect-like speckle projector and the IR camera that sees its pattern on a Scene of planes and boxes.
//
// Geometry: the projector is a pinhole camera placed by projector_from_ir; by default it sits `baseline`
// metres along the IR camera's +x axis with parallel axes and the IR camera's focal length, so image rows
// of the IR camera and of the projector coincide and a pattern dot moves along a row with depth (see
// structured_light.h for the resulting disparity and its sign).
// Pattern: grey Gaussian dots at pseudo-random positions in the projector's image plane, drawn from a seed
// (same seed, same pattern, on every platform), stored as an oversampled raster.
// Rendering: per IR pixel, supersamples x supersamples rays; each finds its scene point, tests whether the
// projector sees it (shadows: no pattern there), samples the pattern there, adds ambient light, all times
// the albedo; then a Gaussian optics blur, shot noise (Poisson) and optional read noise from a seed, and
// 8-bit quantization. Results are identical for every thread count.
#include <cstdint>
#include <opencv2/core.hpp>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"
#include "stereorig/depth/scene.h"

namespace stereorig {

struct SpecklePatternOptions {
  double dot_density = 0.12;    // dots per projector pixel (a Kinect VGA frame shows some 35 000 dots)
  double dot_sigma = 0.55;      // Gaussian radius of one dot, projector pixels
  double min_brightness = 0.4;  // dot peak brightness is uniform in [min_brightness, 1] (a grey pattern)
  int oversampling = 4;         // raster samples per projector pixel and axis
  std::uint64_t seed = 1;
};

class SpeckleProjector {
 public:
  // Kinect-like: a pinhole projector `baseline` m along the IR camera's +x with its focal lengths and rows,
  // wide enough that its pattern covers the whole IR image for every depth >= z_min. baseline may be
  // negative (projector on the -x side).
  SpeckleProjector(const CameraModel& ir, double baseline, double z_min = 0.4,
                   const SpecklePatternOptions& pattern = SpecklePatternOptions());
  // General: any pinhole projector intrinsics (model "pinhole") and pose.
  SpeckleProjector(const CameraModel& ir, const CameraModel& projector, const Rigid3d& projector_from_ir,
                   const SpecklePatternOptions& pattern = SpecklePatternOptions());

  const CameraModel& ir() const { return ir_; }
  const CameraModel& projector() const { return projector_; }
  const Rigid3d& projector_from_ir() const { return projector_from_ir_; }
  const SpecklePatternOptions& pattern_options() const { return pattern_options_; }
  // The projector centre in the IR frame; its x is the baseline of the default geometry.
  Eigen::Vector3d centre_in_ir() const { return projector_from_ir_.InverseOrigin(); }
  // CV_32FC1 raster, oversampling x the projector size; dot peaks in [min_brightness, 1], overlaps add.
  const cv::Mat& pattern() const { return pattern_; }
  int num_dots() const { return num_dots_; }
  // Pattern brightness at projector pixel (u, v) (bilinear in the raster); false outside the projector image.
  bool Sample(double u, double v, float* value) const;

 private:
  void Build();
  CameraModel ir_, projector_;
  Rigid3d projector_from_ir_;
  SpecklePatternOptions pattern_options_;
  cv::Mat pattern_;
  int num_dots_ = 0;
};

struct SpeckleRenderOptions {
  int supersampling = 3;         // s x s rays per IR pixel (anti-aliased dots and edges), 1..8
  double pattern_level = 160.0;  // DN of a full-brightness dot centre on a white surface (before blur)
  double ambient = 12.0;         // DN of ambient IR light on a white surface
  double blur_sigma = 0.5;       // Gaussian optics blur in IR pixels; 0 = off
  // Irradiance times cos(incidence) * (falloff_distance / distance to projector)^2; off: constant.
  bool falloff = false;
  double falloff_distance = 1.0;
  double electrons_per_dn = 8.0;  // shot noise: Poisson(DN * electrons_per_dn) / electrons_per_dn; 0 = off
  double read_noise = 0.0;        // Gaussian read noise, DN
  std::uint64_t noise_seed = 1;
  int num_threads = 0;  // 0 = all hardware threads
};

struct SpeckleFrame {
  cv::Mat ir;     // CV_8UC1 IR image
  cv::Mat depth;  // CV_32FC1 ground-truth depth (camera Z, metres) at pixel centres, NaN where no surface
  cv::Mat lit;    // CV_8UC1, 255 where the pixel centre's scene point receives the pattern (not in the
                  // projector's shadow, inside its field, facing it), else 0
};

// The IR image of `scene` (world frame) seen by projector.ir() at ir_from_world.
SpeckleFrame SimulateSpeckle(const Scene& scene, const SpeckleProjector& projector, const Rigid3d& ir_from_world,
                             const SpeckleRenderOptions& options = SpeckleRenderOptions());

// The reference image: the pattern on a white fronto-parallel plane Z = z0 (IR frame), rendered by the same
// camera and options; without noise unless `noise` (a factory reference is an average of many frames).
cv::Mat SpeckleReference(const SpeckleProjector& projector, double z0,
                         const SpeckleRenderOptions& options = SpeckleRenderOptions(), bool noise = false);

}  // namespace stereorig
