#include "stereorig/depth/error_model.h"

#include <cmath>

#include "stereorig/core/error.h"
#include "stereorig/stereo/triangulate.h"

namespace stereorig {

namespace {
void RequireGeometry(double z, double focal_px, double baseline) {
  Require(std::isfinite(z) && z > 0.0, "z", "a positive depth in metres");
  Require(std::isfinite(focal_px) && focal_px > 0.0, "focal_px", "a positive focal length in pixels");
  Require(std::isfinite(baseline) && baseline > 0.0, "baseline", "a positive baseline in metres");
}
}  // namespace

double DepthUncertainty(double z, double focal_px, double baseline, double sigma_d, double disparity_scale) {
  RequireGeometry(z, focal_px, baseline);
  Require(std::isfinite(sigma_d) && sigma_d >= 0.0, "sigma_d", "a non-negative disparity error");
  Require(std::isfinite(disparity_scale) && disparity_scale > 0.0, "disparity_scale",
          "a positive scale m (d = m d' + n)");
  return z * z * disparity_scale * sigma_d / (focal_px * baseline);
}

double DepthQuantizationStep(double z, double focal_px, double baseline, double disparity_step) {
  RequireGeometry(z, focal_px, baseline);
  Require(std::isfinite(disparity_step) && disparity_step > 0.0, "disparity_step", "a positive disparity step in px");
  return DepthResolution(z, focal_px, baseline, disparity_step);  // the one first-order formula (stereo/)
}

void DepthErrorModel::Validate() const {
  Require(std::isfinite(focal_px) && focal_px > 0.0, "focal_px", "a positive focal length in pixels");
  Require(std::isfinite(baseline) && baseline > 0.0, "baseline", "a positive baseline in metres");
  Require(std::isfinite(sigma_disparity) && sigma_disparity >= 0.0, "sigma_d", "a non-negative disparity error");
  Require(std::isfinite(disparity_step) && disparity_step >= 0.0, "disparity_step", "a non-negative step (0 = none)");
}

double DepthErrorModel::Sigma(double z) const { return DepthUncertainty(z, focal_px, baseline, sigma_disparity); }

double DepthErrorModel::QuantizationStep(double z) const {
  if (disparity_step == 0.0) {
    RequireGeometry(z, focal_px, baseline);
    return 0.0;
  }
  return DepthQuantizationStep(z, focal_px, baseline, disparity_step);
}

double DepthErrorModel::TotalSigma(double z) const {
  const double s = Sigma(z), q = QuantizationStep(z);
  return std::sqrt(s * s + q * q / 12.0);
}

void DepthUncertaintyMap(const DepthView& depth, const DepthErrorModel& model, float* sigma, float* quantization) {
  RequireValidDepth(depth, "depth");
  model.Validate();
  Require(sigma != nullptr, "sigma", "an output buffer");
  const double k_sigma = model.sigma_disparity / (model.focal_px * model.baseline);
  const double k_step = model.disparity_step / (model.focal_px * model.baseline);
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * depth.width + x;
      const float z = depth.At(x, y);
      const float z2 = z * z;  // NaN stays NaN
      sigma[i] = static_cast<float>(z2 * k_sigma);
      if (quantization) quantization[i] = static_cast<float>(z2 * k_step);
    }
  }
}

}  // namespace stereorig
