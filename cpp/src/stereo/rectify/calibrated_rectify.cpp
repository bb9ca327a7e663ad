// Bouguet's calibrated rectification with the definitions of OpenCV 4.6's cv::stereoRectify (see rectify.h).
// Written from the algorithm's description; the points where OpenCV's choices are not obvious are noted
// where they are made, since parity with cv::stereoRectify depends on each of them.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/rectify.h"

namespace stereorig {
namespace {

struct Box {
  double x0, y0, x1, y1;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

// Undistorts pixels through `camera`, rotates by R and projects by K (3x3); throws when a pixel's ray cannot
// be recovered (a lens that folds over, or a fisheye pixel beyond its field of view): the rectification
// would otherwise be built on NaNs.
void RectifyPixels(const CameraModel& camera, const char* which, const double* px, std::size_t n,
                   const Eigen::Matrix3d& R, const Eigen::Matrix3d& K, double* out) {
  Matrix34d P = Matrix34d::Zero();
  P.leftCols<3>() = K;
  if (camera.UndistortPoints(px, n, R, &P, out) != 0) {
    throw InvalidArgument(std::string(which) +
                          ": the lens model does not invert at the image border; cannot rectify this camera");
  }
}

// OpenCV's principal point of one rectified view: the image corners (pixel centres (0, 0) .. (w-1, h-1)),
// undistorted, rotated by R and projected with focal length f about (0, 0); the principal point that centres
// their mean on the image centre ((w - 1) / 2, (h - 1) / 2).
Eigen::Vector2d CentringPrincipalPoint(const CameraModel& camera, const char* which, const Eigen::Matrix3d& R, double f,
                                       int w, int h) {
  const double corners[8] = {0, 0, w - 1.0, 0, 0, h - 1.0, w - 1.0, h - 1.0};
  double q[8];
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = K(1, 1) = f;
  RectifyPixels(camera, which, corners, 4, R, K, q);
  const Eigen::Vector2d mean(0.25 * (q[0] + q[2] + q[4] + q[6]), 0.25 * (q[1] + q[3] + q[5] + q[7]));
  return Eigen::Vector2d((w - 1) * 0.5, (h - 1) * 0.5) - mean;
}

// OpenCV 4.6's sampled rectangles of a rectified view: a 9x9 grid over [0, w] x [0, h] (x * w / 8: one pixel
// past the last pixel centre on the right and bottom, as 4.6 samples; later OpenCV versions use w - 1),
// mapped through (R, K). Outer: bounding box of all samples; inner: the box inside the first/last grid
// column and row.
void SampledBoxes(const CameraModel& camera, const char* which, const Eigen::Matrix3d& R, const Eigen::Matrix3d& K,
                  int w, int h, Box* inner, Box* outer) {
  constexpr int N = 9;
  double px[2 * N * N], q[2 * N * N];
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) {
      px[2 * (j * N + i)] = static_cast<double>(i) * w / (N - 1);
      px[2 * (j * N + i) + 1] = static_cast<double>(j) * h / (N - 1);
    }
  }
  RectifyPixels(camera, which, px, N * N, R, K, q);
  const double inf = std::numeric_limits<double>::infinity();
  *outer = {inf, inf, -inf, -inf};
  *inner = {-inf, -inf, inf, inf};
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) {
      const double u = q[2 * (j * N + i)], v = q[2 * (j * N + i) + 1];
      outer->x0 = std::min(outer->x0, u);
      outer->x1 = std::max(outer->x1, u);
      outer->y0 = std::min(outer->y0, v);
      outer->y1 = std::max(outer->y1, v);
      if (i == 0) inner->x0 = std::max(inner->x0, u);
      if (i == N - 1) inner->x1 = std::min(inner->x1, u);
      if (j == 0) inner->y0 = std::max(inner->y0, v);
      if (j == N - 1) inner->y1 = std::min(inner->y1, v);
    }
  }
}

// The zoom s that fits a box (in the unscaled rectified view with principal point c0) to the new image with
// principal point c, on each of the four sides: OpenCV 4.6 measures to new_w - c (not new_w - 1 - c).
void SideScales(const Box& b, const Eigen::Vector2d& c0, const Eigen::Vector2d& c, int new_w, int new_h,
                double out[4]) {
  out[0] = c.x() / (c0.x() - b.x0);
  out[1] = c.y() / (c0.y() - b.y0);
  out[2] = (new_w - c.x()) / (b.x1 - c0.x());
  out[3] = (new_h - c.y()) / (b.y1 - c0.y());
}

PixelRect ValidRect(const Box& inner, const Eigen::Vector2d& c0, const Eigen::Vector2d& c, double s, int new_w,
                    int new_h) {
  // OpenCV: corner rounded up, size rounded down, then clipped to the image. Values within 1e-6 px of an
  // integer count as that integer: alpha = 0 puts the binding edge exactly on the image border, where plain
  // ceil would turn rounding noise into a lost pixel column (OpenCV's float32 rectangles do that at random).
  const auto up = [](double v) { return static_cast<int>(std::ceil(v - 1e-6)); };
  const auto down = [](double v) { return static_cast<int>(std::floor(v + 1e-6)); };
  const int x = up((inner.x0 - c0.x()) * s + c.x());
  const int y = up((inner.y0 - c0.y()) * s + c.y());
  const int width = down(inner.width() * s);
  const int height = down(inner.height() * s);
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + width, new_w), y1 = std::min(y + height, new_h);
  if (x1 <= x0 || y1 <= y0) return PixelRect{};
  return PixelRect{x0, y0, x1 - x0, y1 - y0};
}

void ResolveImageSize(const CameraModel& left, const CameraModel& right, const StereoRectifyOptions& o, int* w,
                      int* h) {
  Require(o.image_width >= 0 && o.image_height >= 0, "image_size", "must not be negative");
  if (o.image_width > 0 || o.image_height > 0) {
    Require(o.image_width > 0 && o.image_height > 0, "image_size", "needs both width and height");
    for (const CameraModel* cam : {&left, &right}) {
      const char* name = cam == &left ? "left" : "right";
      Require(cam->width() == 0 || (cam->width() == o.image_width && cam->height() == o.image_height), name,
              "camera size " + std::to_string(cam->width()) + "x" + std::to_string(cam->height()) +
                  " differs from image_size " + std::to_string(o.image_width) + "x" + std::to_string(o.image_height));
    }
    *w = o.image_width;
    *h = o.image_height;
    return;
  }
  Require(left.width() > 0 && left.height() > 0, "left", "camera has no image size; pass image_size");
  Require(right.width() == left.width() && right.height() == left.height(), "right",
          "camera size " + std::to_string(right.width()) + "x" + std::to_string(right.height()) +
              " differs from the left camera's " + std::to_string(left.width()) + "x" + std::to_string(left.height()));
  *w = left.width();
  *h = left.height();
}

}  // namespace

StereoRectifyResult StereoRectify(const CameraModel& left, const CameraModel& right, const Rigid3d& right_from_left,
                                  const StereoRectifyOptions& options) {
  RequireRotation(right_from_left.R, "right_from_left.R");
  const Eigen::Vector3d& T = right_from_left.t;
  Require(T.allFinite() && T.norm() > 0, "right_from_left.t", "baseline must be finite and non-zero");
  Require(options.alpha == -1.0 || (options.alpha >= 0.0 && options.alpha <= 1.0), "alpha",
          "expected -1 (default scaling) or a value in [0, 1]");
  Require(options.new_width >= 0 && options.new_height >= 0 && (options.new_width > 0) == (options.new_height > 0),
          "new_size", "expected 0x0 (the image size) or a positive width and height");
  int w = 0, h = 0;
  ResolveImageSize(left, right, options, &w, &h);
  const int new_w = options.new_width > 0 ? options.new_width : w;
  const int new_h = options.new_height > 0 ? options.new_height : h;

  // Each camera turns by half of the rig rotation, towards the other: r_half = R^(-1/2). Then the left frame
  // is r_half^T and the right r_half, which share one orientation; the baseline in it is r_half T.
  const Eigen::Matrix3d r_half = RodriguesToMatrix(-0.5 * MatrixToRodrigues(right_from_left.R));
  const Eigen::Vector3d t_half = r_half * T;
  // The baseline axis: x unless the baseline is mostly vertical (OpenCV: |tx| > |ty| strictly picks x).
  const int axis = std::abs(t_half.x()) > std::abs(t_half.y()) ? 0 : 1;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  target[axis] = t_half[axis] > 0 ? 1.0 : -1.0;
  // The smallest rotation taking the baseline onto that axis (keeps its sign: the rectified baseline is
  // +-x, never flipped).
  Eigen::Vector3d w_axis = t_half.cross(target);
  const double w_norm = w_axis.norm();
  if (w_norm > 0) w_axis *= std::acos(std::abs(t_half[axis]) / t_half.norm()) / w_norm;
  const Eigen::Matrix3d align = RodriguesToMatrix(w_axis);
  const Eigen::Matrix3d R1 = align * r_half.transpose();
  const Eigen::Matrix3d R2 = align * r_half;
  const Eigen::Vector3d t_rect = R2 * T;  // the baseline in the rectified frames: (Tx, 0, 0) or (0, Ty, 0)
  const double baseline_coord = t_rect[axis];

  // One focal length for both views: the mean of the focal lengths across the baseline (fy for a horizontal
  // rig, so rows keep their scale), scaled to the new image's size along that direction.
  const int across = axis ^ 1;
  const double size_ratio = axis == 1 ? 0.5 * new_w / static_cast<double>(w) : 0.5 * new_h / static_cast<double>(h);
  double f = (left.K()(across, across) + right.K()(across, across)) * size_ratio;

  Eigen::Vector2d c1 = CentringPrincipalPoint(left, "left", R1, f, w, h);
  Eigen::Vector2d c2 = CentringPrincipalPoint(right, "right", R2, f, w, h);
  // The coordinate across the baseline must be shared for rows (columns) to be epipolar lines; with
  // zero_disparity the other one too.
  if (options.zero_disparity) {
    c1 = c2 = 0.5 * (c1 + c2);
  } else {
    c1[across] = c2[across] = 0.5 * (c1[across] + c2[across]);
  }

  // Unscaled views (in source image size) -> their sampled inner/outer boxes.
  const auto camera_matrix = [](double focal, const Eigen::Vector2d& c) {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    K(0, 0) = K(1, 1) = focal;
    K(0, 2) = c.x();
    K(1, 2) = c.y();
    return K;
  };
  Box inner1, outer1, inner2, outer2;
  SampledBoxes(left, "left", R1, camera_matrix(f, c1), w, h, &inner1, &outer1);
  SampledBoxes(right, "right", R2, camera_matrix(f, c2), w, h, &inner2, &outer2);

  // Principal points scaled to the new size, then the zoom s chosen by alpha: s0 makes both inner boxes
  // cover the new image (alpha 0), s1 fits both outer boxes inside it (alpha 1).
  const Eigen::Vector2d scale(static_cast<double>(new_w) / w, static_cast<double>(new_h) / h);
  const Eigen::Vector2d n1 = c1.cwiseProduct(scale), n2 = c2.cwiseProduct(scale);
  double s = 1.0;
  if (options.alpha >= 0) {
    double a[4], b[4], c[4], d[4];
    SideScales(inner1, c1, n1, new_w, new_h, a);
    SideScales(inner2, c2, n2, new_w, new_h, b);
    SideScales(outer1, c1, n1, new_w, new_h, c);
    SideScales(outer2, c2, n2, new_w, new_h, d);
    const double s0 = std::max(*std::max_element(a, a + 4), *std::max_element(b, b + 4));
    const double s1 = std::min(*std::min_element(c, c + 4), *std::min_element(d, d + 4));
    s = s0 * (1 - options.alpha) + s1 * options.alpha;
  }
  Require(std::isfinite(s) && s > 0, "cameras", "rectified views degenerate (no finite zoom fits them)");

  StereoRectifyResult out;
  out.width = new_w;
  out.height = new_h;
  out.vertical = axis == 1;
  out.baseline = T.norm();
  StereoRectification& r = out.rectification;
  r.R1 = R1;
  r.R2 = R2;
  const double fs = f * s;
  r.P1 = Matrix34d::Zero();
  r.P1.leftCols<3>() = camera_matrix(fs, n1);
  r.P2 = Matrix34d::Zero();
  r.P2.leftCols<3>() = camera_matrix(fs, n2);
  r.P2(axis, 3) = fs * baseline_coord;
  // Q (x y d 1)^T = (X Y Z W)^T with d = x1 - x2 (y1 - y2 for a vertical rig): Z / W = f' B / (d - (c1 - c2)).
  r.Q = Eigen::Matrix4d::Zero();
  r.Q(0, 0) = r.Q(1, 1) = 1;
  r.Q(0, 3) = -n1.x();
  r.Q(1, 3) = -n1.y();
  r.Q(2, 3) = fs;
  r.Q(3, 2) = -1.0 / baseline_coord;
  r.Q(3, 3) = (n1[axis] - n2[axis]) / baseline_coord;
  out.roi1 = ValidRect(inner1, c1, n1, s, new_w, new_h);
  out.roi2 = ValidRect(inner2, c2, n2, s, new_w, new_h);
  return out;
}

}  // namespace stereorig
