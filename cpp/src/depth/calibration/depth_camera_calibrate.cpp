// color_from_depth and both cameras' intrinsics from IR + colour chessboard views: the mono and stereo calibrations
// of calib/, with the IR camera as the rig's left camera (depth_calibration.h).
#include <string>
#include <utility>
#include <vector>

#include "stereorig/core/error.h"
#include "stereorig/depth/depth_calibration.h"

namespace stereorig {
namespace {

// A camera with another image size and the same parameters and name.
CameraModel Resized(const CameraModel& c, int width, int height) {
  CameraModel out(c.model(), width, height, c.params());
  out.name = c.name;
  return out;
}

}  // namespace

StereoCalibrationResult StereoCalibrateDepthColor(const std::vector<std::vector<Eigen::Vector3d>>& object_points,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& ir_points,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& color_points,
                                                  const CameraModel& ir, const CameraModel& color,
                                                  const StereoCalibrateOptions& options) {
  Require(ir.width() > 0 && ir.height() > 0, "ir", "a camera with an image size");
  Require(color.width() > 0 && color.height() > 0, "color", "a camera with an image size");
  // The stereo solver insists on one image size (a rectified pair needs it); the sizes are not used in its
  // equations, so the colour camera passes through it with the IR camera's size and gets its own back after.
  StereoCalibrationResult r =
      StereoCalibrate(object_points, ir_points, color_points, ir, Resized(color, ir.width(), ir.height()), options);
  r.right = Resized(r.right, color.width(), color.height());
  return r;
}

DepthCameraCalibrationResult CalibrateDepthCamera(const std::vector<std::vector<Eigen::Vector3d>>& ir_object,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& ir_points,
                                                  int ir_width, int ir_height,
                                                  const std::vector<std::vector<Eigen::Vector3d>>& color_object,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& color_points,
                                                  int color_width, int color_height,
                                                  const std::vector<std::pair<int, int>>& pairs,
                                                  const DepthCalibrateOptions& options) {
  Require(ir_object.size() == ir_points.size(), "ir_points",
          "one list per IR view, as ir_object (" + std::to_string(ir_object.size()) + ")");
  Require(color_object.size() == color_points.size(), "color_points",
          "one list per colour view, as color_object (" + std::to_string(color_object.size()) + ")");
  Require(options.depth_offset.allFinite(), "depth_offset", "finite (dx, dy) pixels");
  if (pairs.empty()) throw CalibrationError("pairs: no simultaneous IR + colour view given");
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    Require(i >= 0 && static_cast<std::size_t>(i) < ir_object.size() && j >= 0 &&
                static_cast<std::size_t>(j) < color_object.size(),
            "pairs", "(IR view, colour view) indices in range (pair " + std::to_string(k) + ")");
  }
  DepthCameraCalibrationResult out;
  out.ir = CalibrateCamera(ir_object, ir_points, ir_width, ir_height, options.ir);
  out.color = CalibrateCamera(color_object, color_points, color_width, color_height, options.color);

  // Corners both cameras saw, matched by their board coordinates.
  std::vector<std::vector<Eigen::Vector3d>> object;
  std::vector<std::vector<Eigen::Vector2d>> left, right;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    std::vector<Eigen::Vector3d> X;
    std::vector<Eigen::Vector2d> l, r;
    const auto& Xi = ir_object[static_cast<std::size_t>(i)];
    const auto& Xj = color_object[static_cast<std::size_t>(j)];
    for (std::size_t a = 0; a < Xi.size(); ++a)
      for (std::size_t b = 0; b < Xj.size(); ++b)
        if ((Xi[a] - Xj[b]).norm() <= 1e-9 * std::max(1.0, Xi[a].norm())) {
          X.push_back(Xi[a]);
          l.push_back(ir_points[static_cast<std::size_t>(i)][a]);
          r.push_back(color_points[static_cast<std::size_t>(j)][b]);
          break;
        }
    if (X.size() < 4)
      throw CalibrationError("pair " + std::to_string(k) + ": only " + std::to_string(X.size()) +
                             " corners are seen by both the IR and the colour camera (at least 4 are needed)");
    object.push_back(std::move(X));
    left.push_back(std::move(l));
    right.push_back(std::move(r));
  }
  StereoCalibrateOptions so = options.stereo;
  so.left = options.ir;
  so.right = options.color;
  out.stereo = StereoCalibrateDepthColor(object, left, right, out.ir.camera, out.color.camera, so);
  out.calibration.ir = out.stereo.left;
  out.calibration.color = out.stereo.right;
  out.calibration.color_from_depth = out.stereo.right_from_left;
  out.calibration.depth_offset = options.depth_offset;
  return out;
}

}  // namespace stereorig
