// ChArUco boards: OpenCV's aruco finds the markers and interpolates the chessboard corners between them
// (partial boards give partial ids); our symmetry refiner then moves each corner. The white squares hold
// markers, which are not point-symmetric, so the window stays inside the white margin around each corner.
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>

#include <algorithm>
#include <cmath>

#include "aruco_dictionary.h"
#include "detect_internal.h"

namespace stereorig::calib_internal {

Detection DetectCharuco(const GreyImages& grey, const Target& target, const DetectOptions& options) {
  Detection d;
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(ArucoDictionaryId(target.dictionary));
  const cv::Ptr<cv::aruco::CharucoBoard> board =
      cv::aruco::CharucoBoard::create(target.squares_x, target.squares_y, static_cast<float>(target.square),
                                      static_cast<float>(target.marker), dictionary);
  std::vector<int> marker_ids;
  std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(grey.grey8, dictionary, marker_corners, marker_ids, parameters, rejected);
  if (marker_ids.empty()) {
    d.message = "no " + target.dictionary + " markers found";
    return d;
  }
  // Recovers markers the first pass rejected, using the board layout.
  cv::aruco::refineDetectedMarkers(grey.grey8, board, marker_corners, marker_ids, rejected);
  std::vector<cv::Point2f> corners;
  std::vector<int> cv_ids;
  // minMarkers = 1: a corner next to a single visible marker is kept, so partial boards reach the image edge;
  // our refinement then has to converge on a real X-corner or the corner keeps OpenCV's estimate.
  if (cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey.grey8, board, corners, cv_ids,
                                           cv::noArray(), cv::noArray(), 1) <= 0 ||
      corners.empty()) {
    d.message = std::to_string(marker_ids.size()) + " markers found but no ChArUco corner between them";
    return d;
  }
  // OpenCV's ChArUco ids are row-major over the inner corners, like ours; map through the board's own corner
  // positions anyway, so our ids stay tied to geometry rather than to OpenCV's numbering.
  const int cols = target.GridCols(), rows = target.GridRows();
  for (size_t k = 0; k < corners.size(); ++k) {
    const cv::Point3f& q = board->chessboardCorners[static_cast<size_t>(cv_ids[k])];
    const int c = static_cast<int>(std::lround(q.x / target.square)) - 1;
    const int r = static_cast<int>(std::lround(q.y / target.square)) - 1;
    if (c < 0 || c >= cols || r < 0 || r >= rows) continue;
    d.points.emplace_back(corners[k].x, corners[k].y);
    d.ids.push_back(r * cols + c);
  }
  d.found = !d.points.empty();
  d.method = "charuco";
  d.message = std::to_string(d.points.size()) + " of " + std::to_string(target.CornerCount()) + " corners";
  if (options.refine && d.found) {
    const double margin = (target.square - target.marker) / (2.0 * target.square);
    const double fraction = std::min(options.window_fraction, 1.3 * margin);
    const RefineImage prepared = PrepareRefineImage(grey.grey32, RefineSettings{}.presmooth_sigma);
    RefineDetection(prepared, d, WindowRadii(d.points, d.ids, cols, rows, fraction, options), options);
    d.method += "+symmetry";
    // A corner interpolated from markers that does not converge to an X-corner (occluded, blurred, a wrong
    // marker) is dropped: ChArUco views are partial anyway, and the ids say which corners remain.
    size_t kept = 0;
    for (size_t k = 0; k < d.points.size(); ++k) {
      if (std::isnan(d.sigma[k])) continue;
      d.points[kept] = d.points[k];
      d.ids[kept] = d.ids[k];
      d.sigma[kept] = d.sigma[k];
      ++kept;
    }
    const size_t dropped = d.points.size() - kept;
    d.points.resize(kept);
    d.ids.resize(kept);
    d.sigma.resize(kept);
    d.found = kept > 0;
    d.message = std::to_string(kept) + " of " + std::to_string(target.CornerCount()) + " corners";
    if (dropped) d.message += " (" + std::to_string(dropped) + " dropped: no X-corner where the markers put it)";
  } else {
    d.sigma.assign(d.points.size(), NAN);
  }
  d.grid_residual = NAN;
  return d;
}

}  // namespace stereorig::calib_internal
