#pragma once
// Depth error of a triangulating sensor (structured light against a reference image, or a rectified stereo rig):
// Z = f b / d, so a disparity error sigma_d gives, to first order,
//   sigma_Z = Z^2 sigma_d / (f b)                                           (f in px, b in m, sigma_d in px)
// Khoshelham & Oude Elberink (Sensors 2012) write the Kinect's disparity as a normalized raw value d' with
// d = m d' + n; then sigma_Z = (m / (f b)) Z^2 sigma_d'. `disparity_scale` is that m: pass sigma_d in raw units
// and m = 1/8 for the Kinect's 1/8-pixel raw disparity, or sigma_d in pixels and m = 1 (the default).
// A disparity-quantized sensor can only report depths whose disparities are multiples of a step q (Kinect:
// q = 1/8 px); neighbouring depth levels are Z^2 q / (f b) apart (first order, DepthResolution of stereo/).
#include <cstddef>

#include "stereorig/depth/depth_image.h"

namespace stereorig {

// sigma_Z (m) at depth z (m). Throws InvalidArgument for z, f, b <= 0, sigma_d < 0 or disparity_scale <= 0.
double DepthUncertainty(double z, double focal_px, double baseline, double sigma_d, double disparity_scale = 1.0);

// Spacing (m) of the depth levels at z for disparities quantized in steps of `disparity_step` px.
double DepthQuantizationStep(double z, double focal_px, double baseline, double disparity_step = 0.125);

struct DepthErrorModel {
  double focal_px = 580.0;        // f (px) of the triangulation (IR camera / rectified P1(0,0))
  double baseline = 0.075;        // b (m)
  double sigma_disparity = 0.07;  // px; about 4 cm at 5 m for the Kinect geometry (Khoshelham 2012's maximum)
  double disparity_step = 0.125;  // px; 0 for a sensor without disparity quantization

  // Throws InvalidArgument naming the field that is out of range.
  void Validate() const;
  double Sigma(double z) const;             // DepthUncertainty
  double QuantizationStep(double z) const;  // 0 when disparity_step == 0
  // Random error plus uniform quantization noise (step^2 / 12), valid when sigma_d is at least about step / 2
  // (the noise dithers the quantizer); below that the quantization error is systematic, not random.
  double TotalSigma(double z) const;
};

// Per-pixel maps for a depth image: sigma_Z and (if quantization != nullptr) the level spacing, metres, NaN
// where the depth has no value. Both have width * height floats.
void DepthUncertaintyMap(const DepthView& depth, const DepthErrorModel& model, float* sigma, float* quantization);

}  // namespace stereorig
