// The checks every format applies to what it read: camera construction from K and the distortion,
// rotations, and the consistency of a Calibration's camera chain and rectification.
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <cstddef>
#include <exception>
#include <string>
#include <vector>

#include "io_common.h"

namespace stereorig {
namespace io_internal {

CameraModel MakeCamera(const std::string& path, const std::string& key, ModelId model, const Eigen::Matrix3d& K,
                       const std::vector<double>& dist, int width, int height) {
  if (!K.allFinite()) Fail(path, key, "values must be finite");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    Fail(path, key, "expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  if (K(0, 1) != 0) Fail(path, key, "skew K[0][1] = " + FormatDouble(K(0, 1)) + " is not supported (must be 0)");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0))
    Fail(path, key,
         "focal lengths must be positive, got fx = " + FormatDouble(K(0, 0)) + ", fy = " + FormatDouble(K(1, 1)));
  for (double d : dist)
    if (!std::isfinite(d)) Fail(path, key, "distortion coefficients must be finite");
  try {
    return CameraModel::FromK(model, K, dist, width, height);
  } catch (const std::exception& e) {
    Fail(path, key, e.what());
  }
}

void CheckRotation(const std::string& path, const std::string& key, const Eigen::Matrix3d& R) {
  if (!R.allFinite()) Fail(path, key, "values must be finite");
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= 1e-3) || !(R.determinant() > 0))
    Fail(
        path, key,
        "not a rotation matrix (R^T R - I up to " + FormatDouble(err) + ", det " + FormatDouble(R.determinant()) + ")");
}

bool AllZeroFrom(const std::vector<double>& d, std::size_t from) {
  for (std::size_t i = from; i < d.size(); ++i)
    if (d[i] != 0) return false;
  return true;
}

void CheckChain(const std::string& path, const Calibration& calib) {
  const std::size_t n = calib.cameras.size();
  if (n > 0 && !calib.cam_from_prev.empty() && calib.cam_from_prev.size() != n - 1)
    Fail(path, "cam_from_prev",
         "holds " + std::to_string(calib.cam_from_prev.size()) + " transforms for " + std::to_string(n) +
             " cameras (expected none or " + std::to_string(n - 1) + ")");
  for (std::size_t k = 0; k < calib.cam_from_prev.size(); ++k) {
    const Rigid3d& T = calib.cam_from_prev[k];
    if (!T.R.allFinite() || !T.t.allFinite())
      Fail(path, "cam_from_prev[" + std::to_string(k) + "]", "values must be finite");
  }
  if (calib.rectification) {
    const StereoRectification& r = *calib.rectification;
    if (!r.R1.allFinite() || !r.R2.allFinite() || !r.P1.allFinite() || !r.P2.allFinite() || !r.Q.allFinite())
      Fail(path, "rectification", "values must be finite");
  }
}

}  // namespace io_internal
}  // namespace stereorig
