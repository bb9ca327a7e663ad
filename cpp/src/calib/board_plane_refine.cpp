#include "stereorig/calib/board_plane_refine.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "corner_refine.h"
#include "stereorig/core/error.h"

namespace stereorig {

int RefineInBoardPlane(const cv::Mat& image, const CameraModel& camera, const Rigid3d& cam_from_board,
                       const Target& target, const std::vector<int>& ids, std::vector<Eigen::Vector2d>& points,
                       const DetectOptions& options) {
  Require(!image.empty(), "image", "a non-empty image");
  Require(image.cols == camera.width() && image.rows == camera.height(), "image", "the camera's image size");
  Require(ids.size() == points.size(), "points", "one point per id");
  if (ids.empty()) return 0;
  const int cols = target.GridCols();
  const double s = target.square;
  const std::vector<Eigen::Vector3d> board = target.ObjectPoints(ids);

  // Grid extent of the seen corners, one square of margin, and a raster scale near the image's own
  // (median apparent square side), so resampling neither invents nor discards much detail.
  int cmin = cols, cmax = 0, rmin = target.GridRows(), rmax = 0;
  std::vector<double> sides;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const int c = ids[k] % cols, r = ids[k] / cols;
    cmin = std::min(cmin, c), cmax = std::max(cmax, c), rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    Eigen::Vector2d a, b;
    if (camera.Project(cam_from_board * board[k], &a) &&
        camera.Project(cam_from_board * (board[k] + Eigen::Vector3d(s, 0, 0)), &b))
      sides.push_back((b - a).norm());
  }
  if (sides.empty()) return 0;
  std::nth_element(sides.begin(), sides.begin() + static_cast<std::ptrdiff_t>(sides.size() / 2), sides.end());
  const double pps = std::clamp(std::round(sides[sides.size() / 2]), 8.0, 80.0);  // raster pixels per square
  const double x0 = (cmin - 1) * s, y0 = (rmin - 1) * s;
  const int W = static_cast<int>((cmax - cmin + 2) * pps) + 1;
  const int H = static_cast<int>((rmax - rmin + 2) * pps) + 1;

  cv::Mat map_x(H, W, CV_32F), map_y(H, W, CV_32F);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d X(x0 + u * s / pps, y0 + v * s / pps, 0);
      Eigen::Vector2d uv;
      const bool ok = camera.Project(cam_from_board * X, &uv);
      map_x.at<float>(v, u) = ok ? static_cast<float>(uv.x()) : -1e6f;
      map_y.at<float>(v, u) = ok ? static_cast<float>(uv.y()) : -1e6f;
    }
  }
  cv::Mat plane;
  cv::remap(calib_internal::ToGreyFloat(image), plane, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REPLICATE);

  std::vector<Eigen::Vector2d> raster(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k)
    raster[k] = Eigen::Vector2d((board[k].x() - x0) * pps / s, (board[k].y() - y0) * pps / s);
  const std::vector<Eigen::Vector2d> start = raster;
  const double radius = std::clamp(options.window_fraction * pps, options.min_window_radius, options.max_window_radius);
  RefineCorners(plane, raster, std::vector<double>(ids.size(), radius), options);

  int updated = 0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (!raster[k].allFinite() || (raster[k] - start[k]).norm() > 0.25 * pps) continue;
    const Eigen::Vector3d X(x0 + raster[k].x() * s / pps, y0 + raster[k].y() * s / pps, 0);
    Eigen::Vector2d uv;
    if (!camera.Project(cam_from_board * X, &uv) || !uv.allFinite()) continue;
    points[k] = uv;
    ++updated;
  }
  return updated;
}

}  // namespace stereorig
