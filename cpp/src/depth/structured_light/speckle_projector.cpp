// The speckle projector: a pinhole "camera" beside the IR camera and its pseudo-random dot raster.
#include <algorithm>
#include <cmath>

#include "counter_rng.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/speckle_simulator.h"

namespace stereorig {
namespace {

void CheckPattern(const SpecklePatternOptions& p) {
  Require(std::isfinite(p.dot_density) && p.dot_density > 0.0 && p.dot_density <= 2.0, "dot_density",
          "expected dots per projector pixel in (0, 2], got " + std::to_string(p.dot_density));
  Require(std::isfinite(p.dot_sigma) && p.dot_sigma >= 0.2 && p.dot_sigma <= 5.0, "dot_sigma",
          "expected a dot radius in [0.2, 5] projector pixels, got " + std::to_string(p.dot_sigma));
  Require(p.min_brightness >= 0.0 && p.min_brightness <= 1.0, "min_brightness", "expected a value in [0, 1]");
  Require(p.oversampling >= 1 && p.oversampling <= 8, "oversampling",
          "expected 1..8 raster samples per projector pixel, got " + std::to_string(p.oversampling));
}

// The narrowest projector with the IR camera's focal lengths, `baseline` m along x, whose image covers
// every IR pixel for depths >= z_min: an IR column x sees projector column x - f b / Z + (cx_p - cx).
CameraModel KinectLikeIntrinsics(const CameraModel& ir, double baseline, double z_min) {
  Require(std::isfinite(baseline) && baseline != 0.0, "baseline", "expected a finite non-zero baseline in metres");
  Require(std::isfinite(z_min) && z_min > 0.0, "z_min", "expected a positive nearest depth in metres");
  Require(ir.width() > 0 && ir.height() > 0, "ir", "expected a camera with a positive image size");
  const double shift = ir.fx() * baseline / z_min;  // largest dot displacement, signed like the baseline
  const int margin = 8;                             // dot tails and distortion slack
  const int extra = static_cast<int>(std::ceil(std::abs(shift))) + 2 * margin;
  // Columns needed: [x_min - shift, x_max] for b > 0, [x_min, x_max - shift] for b < 0.
  const double cx = ir.cx() + (baseline > 0.0 ? std::ceil(shift) + margin : margin);
  return CameraModel(ModelId::kPinhole, ir.width() + extra, ir.height() + 2 * margin,
                     {ir.fx(), ir.fy(), cx, ir.cy() + margin});
}

Rigid3d BesideIr(double baseline) { return Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-baseline, 0, 0)); }

}  // namespace

SpeckleProjector::SpeckleProjector(const CameraModel& ir, double baseline, double z_min,
                                   const SpecklePatternOptions& pattern)
    : SpeckleProjector(ir, KinectLikeIntrinsics(ir, baseline, z_min), BesideIr(baseline), pattern) {}

SpeckleProjector::SpeckleProjector(const CameraModel& ir, const CameraModel& projector,
                                   const Rigid3d& projector_from_ir, const SpecklePatternOptions& pattern)
    : ir_(ir), projector_(projector), projector_from_ir_(projector_from_ir), pattern_options_(pattern) {
  Require(ir.width() > 0 && ir.height() > 0, "ir", "expected a camera with a positive image size");
  Require(projector.model() == ModelId::kPinhole && projector.width() >= 2 && projector.height() >= 2, "projector",
          "expected pinhole intrinsics of at least 2 x 2 pixels");
  Require(projector.width() <= 8192 && projector.height() <= 8192, "projector", "expected at most 8192 x 8192 pixels");
  Require(projector_from_ir.R.allFinite() && projector_from_ir.t.allFinite() &&
              (projector_from_ir.R.transpose() * projector_from_ir.R - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "projector_from_ir", "expected a rigid pose");
  CheckPattern(pattern);
  Build();
}

void SpeckleProjector::Build() {
  const SpecklePatternOptions& p = pattern_options_;
  const int s = p.oversampling, w = projector_.width(), h = projector_.height();
  pattern_ = cv::Mat::zeros(h * s, w * s, CV_32FC1);
  // Dots over the image plus a 3-sigma border, so the image edge has the same density as its middle.
  const double pad = 3.0 * p.dot_sigma;
  const double area = (w + 2 * pad) * (h + 2 * pad);
  num_dots_ = static_cast<int>(std::lround(p.dot_density * area));
  speckle_detail::CounterRng rng(p.seed, 0x5eed);
  const double sigma = p.dot_sigma * s, inv2s2 = 1.0 / (2.0 * sigma * sigma);
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  for (int i = 0; i < num_dots_; ++i) {
    const double u = -0.5 - pad + rng.Uniform() * (w + 2 * pad), v = -0.5 - pad + rng.Uniform() * (h + 2 * pad);
    const double peak = p.min_brightness + (1.0 - p.min_brightness) * rng.Uniform();
    // Raster sample (i, j) sits at projector pixel ((i + 0.5) / s - 0.5, ...).
    const double ru = (u + 0.5) * s - 0.5, rv = (v + 0.5) * s - 0.5;
    const int c0 = std::max(0, static_cast<int>(std::floor(ru)) - radius);
    const int c1 = std::min(pattern_.cols - 1, static_cast<int>(std::ceil(ru)) + radius);
    const int r0 = std::max(0, static_cast<int>(std::floor(rv)) - radius);
    const int r1 = std::min(pattern_.rows - 1, static_cast<int>(std::ceil(rv)) + radius);
    for (int r = r0; r <= r1; ++r) {
      float* row = pattern_.ptr<float>(r);
      const double dv2 = (r - rv) * (r - rv);
      for (int c = c0; c <= c1; ++c)
        row[c] += static_cast<float>(peak * std::exp(-((c - ru) * (c - ru) + dv2) * inv2s2));
    }
  }
}

bool SpeckleProjector::Sample(double u, double v, float* value) const {
  const int s = pattern_options_.oversampling;
  if (!(u >= -0.5 && v >= -0.5 && u < projector_.width() - 0.5 && v < projector_.height() - 0.5)) return false;
  const double ru = std::clamp((u + 0.5) * s - 0.5, 0.0, pattern_.cols - 1.0);
  const double rv = std::clamp((v + 0.5) * s - 0.5, 0.0, pattern_.rows - 1.0);
  const int c = std::min(static_cast<int>(ru), pattern_.cols - 2),
            r = std::min(static_cast<int>(rv), pattern_.rows - 2);
  const float a = static_cast<float>(ru - c), b = static_cast<float>(rv - r);
  const float* r0 = pattern_.ptr<float>(r);
  const float* r1 = pattern_.ptr<float>(r + 1);
  *value = (1 - b) * ((1 - a) * r0[c] + a * r0[c + 1]) + b * ((1 - a) * r1[c] + a * r1[c + 1]);
  return true;
}

}  // namespace stereorig
