#pragma once
// Stereo rectification: rotate both cameras of a rig so that their image rows (or columns, for a vertical rig)
// become epipolar lines, then remap image pairs onto those rectified views.
//  - StereoRectify: calibrated, Bouguet's method with the definitions of OpenCV 4.6's cv::stereoRectify
//    (R1 R2 P1 P2 Q, alpha, new image size, valid ROIs, zero-disparity option), for every camera model:
//    lenses are inverted through CameraModel, never through a plumb_bob-only formula.
//  - StereoRectifyUncalibrated: Hartley's method from F and matched pixels (like cv::stereoRectifyUncalibrated).
//  - StereoRectifier: both rectification maps built once, then one remap per image pair.
//  - RosRectifiedCameras: the left/right CameraModel with camera_info's R and P set (right P holds Tx = -fx' B).
// Plain Eigen types except where images are involved (StereoRectifier).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/io.h"
#include "stereorig/camera/rigid3.h"
#include "stereorig/camera/undistort.h"

namespace stereorig {

// A pixel rectangle [x, x + width) x [y, y + height), like cv::Rect.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const PixelRect& o) const { return x == o.x && y == o.y && width == o.width && height == o.height; }
  bool operator!=(const PixelRect& o) const { return !(*this == o); }
};

struct StereoRectifyOptions {
  // CALIB_ZERO_DISPARITY (OpenCV's default too): both rectified views share one principal point, so points at
  // infinity have zero disparity. Off: only the coordinate across the baseline is shared (cy for a horizontal
  // rig), each view keeps its own cx and Q(3, 3) becomes (cx1 - cx2) / Tx.
  bool zero_disparity = true;
  // -1: OpenCV's default scaling (focal length = mean of the two focal lengths across the baseline, no
  // zoom); 0: zoomed so only valid pixels remain; 1: every source pixel kept; values in between blend.
  double alpha = -1.0;
  // Size of the rectified images; 0 x 0: the cameras' size.
  int new_width = 0, new_height = 0;
  // Size of the source images; 0 x 0: the cameras' size (then both cameras must have the same, non-zero
  // size). Given explicitly, it must equal the size of every camera that has one.
  int image_width = 0, image_height = 0;
};

struct StereoRectifyResult {
  // R1 R2: rotations from each camera's frame to its rectified frame; P1 P2: 3x4 projections of the rectified
  // views, in the left rectified frame ([K1' | 0] and [K2' | (f' Tx, 0, 0)^T] for a horizontal rig, where
  // Tx = (R2 T)_x < 0 when the right camera sits at +x); Q: 4x4 disparity-to-depth matrix
  // [1 0 0 -cx1; 0 1 0 -cy1; 0 0 0 f'; 0 0 -1/Tx (cx1 - cx2)/Tx] (cy in place of cx for a vertical rig).
  StereoRectification rectification;
  // Rectangles of the rectified images in which every pixel comes from inside the source image (judged on the
  // 9x9 sample grid, as OpenCV does; edges within 1e-6 px of an integer count as that integer, so alpha = 0
  // gives the whole image).
  PixelRect roi1, roi2;
  int width = 0, height = 0;  // the rectified images' size
  bool vertical = false;      // baseline mostly along y: rectified columns are the epipolar lines
  double baseline = 0;        // |T| in the units of T
};

// Bouguet's rectification as cv::stereoRectify (OpenCV 4.6) defines it, right_from_left = OpenCV's (R, T):
// half of R's rotation applied to each camera, then a common rotation that aligns the baseline with x (or y
// when |T_y| >= |T_x| after the half rotations), one focal length for both views, principal points centring
// each view's undistorted image corners, alpha scaling from each view's sampled inner/outer rectangles (a 9x9
// grid over [0, w] x [0, h], as OpenCV 4.6 samples it), ROIs from the inner rectangles.
// Agreement with cv::stereoRectify: R1 R2 to 1e-14; P1 P2 Q to ~3e-7 relative (OpenCV's float32 intermediate
// points) when its internal undistortion (5 fixed-point iterations) converges; with strong lenses that stops
// short (~0.05 px at the image corners of the opencv-doc rig: 1.5e-5 relative) and ours is the converged value.
// Throws InvalidArgument for a non-rotation R, a zero or non-finite baseline, mismatched or missing image
// sizes, alpha outside {-1} U [0, 1], a negative new size, or lenses that do not invert at the sampled pixels.
StereoRectifyResult StereoRectify(const CameraModel& left, const CameraModel& right, const Rigid3d& right_from_left,
                                  const StereoRectifyOptions& options = {});

struct UncalibratedRectification {
  Eigen::Matrix3d H1, H2;        // pixel homographies for the left and right image (rectified = H * pixel)
  std::vector<uint8_t> inliers;  // per match: 1 when it passed the epipolar-distance threshold and was used
  std::size_t num_inliers = 0;
};

// Hartley's rectification from a fundamental matrix (m2^T F m1 = 0) and matched pixels, like
// cv::stereoRectifyUncalibrated: F is made rank 2, H2 sends the right epipole to infinity along x about the
// image centre (round((w - 1) / 2), round((h - 1) / 2)), H1 = Ha H0 with H0 compatible with F and the affine
// Ha minimizing the matches' horizontal disparity; both are mirrored when the epipole lies at -x.
// threshold > 0: matches farther than `threshold` px from either epipolar line are left out.
// left_points / right_points: n (u, v) rows each. Throws InvalidArgument for bad sizes, non-finite input or a
// rank < 2 F; CalibrationError when fewer than 8 matches remain or they are degenerate (e.g. collinear).
UncalibratedRectification StereoRectifyUncalibrated(const double* left_points, const double* right_points,
                                                    std::size_t n, const Eigen::Matrix3d& F, int width, int height,
                                                    double threshold = 5.0);

// Rectification maps of one view (CV_32FC1, like cv::initUndistortRectifyMap with R_i, P_i): camera 0 = left.
void StereoRectifyMaps(const CameraModel& camera, const StereoRectifyResult& rect, int camera_index, cv::Mat* map_x,
                       cv::Mat* map_y);

// Both views' maps built once, each image pair remapped bilinearly (fixed-point maps, like Undistorter).
class StereoRectifier {
 public:
  StereoRectifier(const CameraModel& left, const CameraModel& right, const StereoRectifyResult& rect);
  StereoRectifier(const CameraModel& left, const CameraModel& right, const Rigid3d& right_from_left,
                  const StereoRectifyOptions& options = {});

  // Rectified (left, right); each image must have its camera's size. Any depth / channels cv::remap takes.
  std::pair<cv::Mat, cv::Mat> operator()(const cv::Mat& left_image, const cv::Mat& right_image) const;

  const StereoRectifyResult& rectification() const { return rect_; }
  const Undistorter& left() const { return left_; }  // maps: left().map_x(), left().map_y()
  const Undistorter& right() const { return right_; }

 private:
  StereoRectifyResult rect_;
  Undistorter left_, right_;
};

// ROS camera_info convention: copies of the cameras with rectification R_i and projection P_i set; the right
// P holds Tx = P2(0, 3) = -fx' B for a right camera at +x (for a vertical rig P2(1, 3) holds Ty instead).
std::pair<CameraModel, CameraModel> RosRectifiedCameras(const CameraModel& left, const CameraModel& right,
                                                        const StereoRectifyResult& rect);

}  // namespace stereorig
