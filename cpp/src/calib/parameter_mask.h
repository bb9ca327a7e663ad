#pragma once
// Which camera parameters a calibration estimates, from the user's options (OpenCV's CALIB_FIX_* flags,
// ROS's -k), and the values the held ones keep.
#include <string>
#include <vector>

#include "stereorig/calib/calibrate.h"

namespace stereorig::calib_internal {

struct ParameterMask {
  std::vector<bool> free;    // per parameter of the model
  std::vector<bool> zeroed;  // held at exactly zero (beyond num_radial, zero_tangent_dist)
  double aspect_ratio = 0;   // > 0: fx = aspect_ratio * fy

  std::vector<int> FixedIndices() const;
  int NumFree() const;
};

// Validates the options against the model and builds the mask. aspect_ratio comes from `initial_params`.
ParameterMask MakeParameterMask(const CalibrateOptions& options, const std::vector<double>& initial_params);

}  // namespace stereorig::calib_internal
