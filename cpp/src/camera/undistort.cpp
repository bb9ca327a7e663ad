#include "stereorig/camera/undistort.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "stereorig/core/error.h"

namespace stereorig {

void UndistortRectifyMap(const CameraModel& camera, const Eigen::Matrix3d& R, const Eigen::Matrix3d& new_K,
                         cv::Size new_size, cv::Mat* map_x, cv::Mat* map_y) {
  Require(new_size.width > 0 && new_size.height > 0, "size", "new image size must be positive");
  Require(new_size.width <= kMaxImageSide && new_size.height <= kMaxImageSide, "size",
          "a new image size of at most " + std::to_string(kMaxImageSide) + " pixels per side");
  Require(R.allFinite() && std::abs(R.determinant()) > 1e-12, "R", "must be a finite, invertible 3x3 matrix");
  Require(new_K.allFinite() && std::abs(new_K.determinant()) > 1e-12, "new_K",
          "must be a finite, invertible 3x3 matrix");
  // Pixel (u, v, 1) of the new image -> ray in the camera frame, one matrix for both steps.
  const Eigen::Matrix3d back = (new_K * R).inverse();
  map_x->create(new_size, CV_32FC1);
  map_y->create(new_size, CV_32FC1);
  const double* params = camera.params().data();
  DispatchModel(camera.model(), [&](auto model) {
    using Model = decltype(model);
    cv::parallel_for_(cv::Range(0, new_size.height), [&](const cv::Range& rows) {
      for (int v = rows.start; v < rows.end; ++v) {
        float* mx = map_x->ptr<float>(v);
        float* my = map_y->ptr<float>(v);
        const Eigen::Vector3d row_start = back.col(1) * v + back.col(2);  // the ray is linear in u
        for (int u = 0; u < new_size.width; ++u) {
          const Eigen::Vector3d ray = row_start + back.col(0) * u;
          double uv[2];
          if (ImgFromCam<Model>(params, ray.data(), uv) && std::isfinite(uv[0]) && std::isfinite(uv[1])) {
            mx[u] = static_cast<float>(uv[0]);
            my[u] = static_cast<float>(uv[1]);
          } else {
            mx[u] = my[u] = -1.0f;
          }
        }
      }
    });
    return 0;
  });
}

namespace {

void RequireFrameSize(const CameraModel& camera, const cv::Mat& image) {
  Require(!image.empty(), "image", "must not be empty");
  if (camera.width() > 0) {
    Require(image.cols == camera.width() && image.rows == camera.height(), "image",
            "size " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + " differs from the camera's " +
                std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
  }
}

}  // namespace

Undistorter::Undistorter(const CameraModel& camera, const Eigen::Matrix3d& R, const Eigen::Matrix3d& new_K,
                         cv::Size new_size)
    : camera_(camera), new_K_(new_K), new_size_(new_size) {
  UndistortRectifyMap(camera, R, new_K, new_size, &map_x_, &map_y_);
  cv::convertMaps(map_x_, map_y_, fixed_xy_, fixed_a_, CV_16SC2);
}

cv::Mat Undistorter::operator()(const cv::Mat& image) const {
  RequireFrameSize(camera_, image);
  cv::Mat out;
  cv::remap(image, out, fixed_xy_, fixed_a_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

cv::Mat Undistort(const CameraModel& camera, const cv::Mat& image, const Eigen::Matrix3d* new_K) {
  RequireFrameSize(camera, image);
  return Undistorter(camera, Eigen::Matrix3d::Identity(), new_K ? *new_K : camera.K(), image.size())(image);
}

namespace {

struct Rect2d {
  double x0, y0, x1, y1;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

// Undistorts a 9x9 grid spanning the image (through R = I and the 3x3 `P`, or to the normalized plane when
// P is null) and returns the bounding box of all of it (outer) and the largest box inside its border (inner).
void GridRectangles(const CameraModel& camera, const Eigen::Matrix3d* P, Rect2d* inner, Rect2d* outer) {
  constexpr int N = 9;
  const double w = camera.width(), h = camera.height();
  const double inf = std::numeric_limits<double>::infinity();
  *outer = {inf, inf, -inf, -inf};
  *inner = {-inf, -inf, inf, inf};
  Matrix34d P34 = Matrix34d::Zero();
  if (P) P34.leftCols<3>() = *P;
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) {
      const double px[2] = {i * (w - 1) / (N - 1), j * (h - 1) / (N - 1)};
      double q[2];
      if (camera.UndistortPoints(px, 1, Eigen::Matrix3d::Identity(), P ? &P34 : nullptr, q) != 0) {
        throw InvalidArgument("camera: the distortion does not invert at image pixel (" + std::to_string(px[0]) + ", " +
                              std::to_string(px[1]) + "); cannot choose a new camera matrix");
      }
      outer->x0 = std::min(outer->x0, q[0]);
      outer->y0 = std::min(outer->y0, q[1]);
      outer->x1 = std::max(outer->x1, q[0]);
      outer->y1 = std::max(outer->y1, q[1]);
      if (i == 0) inner->x0 = std::max(inner->x0, q[0]);
      if (i == N - 1) inner->x1 = std::min(inner->x1, q[0]);
      if (j == 0) inner->y0 = std::max(inner->y0, q[1]);
      if (j == N - 1) inner->y1 = std::min(inner->y1, q[1]);
    }
  }
}

}  // namespace

Eigen::Matrix3d OptimalNewK(const CameraModel& camera, double alpha, cv::Size new_size, cv::Rect* valid_roi) {
  Require(alpha >= 0 && alpha <= 1, "alpha", "must be in [0, 1]");
  Require(camera.width() > 1 && camera.height() > 1, "camera", "needs its image size to choose a new K");
  if (new_size.width <= 0 || new_size.height <= 0) new_size = cv::Size(camera.width(), camera.height());
  Rect2d inner, outer;
  GridRectangles(camera, nullptr, &inner, &outer);
  Require(inner.width() > 0 && inner.height() > 0, "camera", "distortion leaves no valid image area");
  // The inner box mapped onto the new image (alpha = 0: only valid pixels) blended with the outer box
  // (alpha = 1: every source pixel visible).
  const double W = new_size.width - 1, H = new_size.height - 1;
  const double fx0 = W / inner.width(), fy0 = H / inner.height();
  const double fx1 = W / outer.width(), fy1 = H / outer.height();
  const double cx0 = -fx0 * inner.x0, cy0 = -fy0 * inner.y0;
  const double cx1 = -fx1 * outer.x0, cy1 = -fy1 * outer.y0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = fx0 * (1 - alpha) + fx1 * alpha;
  K(1, 1) = fy0 * (1 - alpha) + fy1 * alpha;
  K(0, 2) = cx0 * (1 - alpha) + cx1 * alpha;
  K(1, 2) = cy0 * (1 - alpha) + cy1 * alpha;
  if (valid_roi) {
    GridRectangles(camera, &K, &inner, &outer);
    const cv::Rect r(cv::Point(static_cast<int>(std::ceil(inner.x0)), static_cast<int>(std::ceil(inner.y0))),
                     cv::Point(static_cast<int>(std::floor(inner.x1)), static_cast<int>(std::floor(inner.y1))));
    *valid_roi = r & cv::Rect(0, 0, new_size.width, new_size.height);
  }
  return K;
}

}  // namespace stereorig
