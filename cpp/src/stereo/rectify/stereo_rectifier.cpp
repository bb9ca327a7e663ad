// Rectification maps, the StereoRectifier (maps built once, remap per pair) and ROS camera_info cameras.
#include <string>

#include "stereorig/core/error.h"
#include "stereorig/stereo/rectify.h"

namespace stereorig {
namespace {

void RequireIndex(int camera_index) {
  Require(camera_index == 0 || camera_index == 1, "camera_index", "expected 0 (left) or 1 (right)");
}

const Eigen::Matrix3d& ViewRotation(const StereoRectifyResult& rect, int camera_index) {
  RequireIndex(camera_index);
  return camera_index == 0 ? rect.rectification.R1 : rect.rectification.R2;
}

Eigen::Matrix3d ViewMatrix(const StereoRectifyResult& rect, int camera_index) {
  RequireIndex(camera_index);
  return (camera_index == 0 ? rect.rectification.P1 : rect.rectification.P2).leftCols<3>();
}

cv::Size RectifiedSize(const StereoRectifyResult& rect) {
  Require(rect.width > 0 && rect.height > 0, "rect", "rectified image size must be positive");
  return cv::Size(rect.width, rect.height);
}

}  // namespace

void StereoRectifyMaps(const CameraModel& camera, const StereoRectifyResult& rect, int camera_index, cv::Mat* map_x,
                       cv::Mat* map_y) {
  Require(map_x != nullptr && map_y != nullptr, "map_x/map_y", "null output");
  UndistortRectifyMap(camera, ViewRotation(rect, camera_index), ViewMatrix(rect, camera_index), RectifiedSize(rect),
                      map_x, map_y);
}

StereoRectifier::StereoRectifier(const CameraModel& left, const CameraModel& right, const StereoRectifyResult& rect)
    : rect_(rect),
      left_(left, ViewRotation(rect, 0), ViewMatrix(rect, 0), RectifiedSize(rect)),
      right_(right, ViewRotation(rect, 1), ViewMatrix(rect, 1), RectifiedSize(rect)) {}

StereoRectifier::StereoRectifier(const CameraModel& left, const CameraModel& right, const Rigid3d& right_from_left,
                                 const StereoRectifyOptions& options)
    : StereoRectifier(left, right, StereoRectify(left, right, right_from_left, options)) {}

std::pair<cv::Mat, cv::Mat> StereoRectifier::operator()(const cv::Mat& left_image, const cv::Mat& right_image) const {
  Require(left_image.size() == right_image.size(), "images",
          "left " + std::to_string(left_image.cols) + "x" + std::to_string(left_image.rows) + " and right " +
              std::to_string(right_image.cols) + "x" + std::to_string(right_image.rows) + " differ in size");
  Require(left_image.type() == right_image.type(), "images", "left and right differ in type");
  return {left_(left_image), right_(right_image)};
}

std::pair<CameraModel, CameraModel> RosRectifiedCameras(const CameraModel& left, const CameraModel& right,
                                                        const StereoRectifyResult& rect) {
  const StereoRectification& r = rect.rectification;
  Require(r.P1.allFinite() && r.P2.allFinite() && r.R1.allFinite() && r.R2.allFinite(), "rect",
          "R1 R2 P1 P2 must be finite");
  std::pair<CameraModel, CameraModel> out(left, right);
  out.first.set_rectification(r.R1);
  out.first.set_projection(r.P1);
  // P2 as OpenCV builds it: [K' | (fx' Tx, 0, 0)^T] with Tx = (R2 T)_x = -B for a right camera at +x, which
  // is exactly camera_info's Tx = -fx' B.
  out.second.set_rectification(r.R2);
  out.second.set_projection(r.P2);
  return out;
}

}  // namespace stereorig
