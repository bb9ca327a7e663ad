#pragma once
// Calibration targets: a plain chessboard or a ChArUco board, described by their inner-corner grid.
// Both share one corner numbering, so detections, object points and stereo pairs agree on ids:
//   id = r * cols + c,  object point = (c * square, r * square, 0)  (metres; x along cols, y along rows),
// with the origin at the first inner corner. For ChArUco, cols = squares_x - 1 and rows = squares_y - 1,
// and the ids equal OpenCV's ChArUco corner ids.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace stereorig {

enum class TargetKind { kChessboard, kCharuco };

struct Target {
  TargetKind kind = TargetKind::kChessboard;
  // Chessboard: inner corners per row (cols) and per column (rows), e.g. 9 x 6 for OpenCV's sample board.
  int cols = 0;
  int rows = 0;
  double square = 0.0;  // side of one square, metres
  // ChArUco only: squares (not corners) per row / column, marker side (metres, < square) and the OpenCV
  // aruco dictionary name ("DICT_4X4_50", "DICT_5X5_100", ..., "DICT_ARUCO_ORIGINAL").
  int squares_x = 0;
  int squares_y = 0;
  double marker = 0.0;
  std::string dictionary;

  // A chessboard with cols x rows inner corners. Throws InvalidArgument on bad sizes.
  static Target Chessboard(int cols, int rows, double square);
  // A ChArUco board with squares_x x squares_y squares. Throws InvalidArgument on bad sizes or dictionary.
  static Target Charuco(int squares_x, int squares_y, double square, double marker, const std::string& dictionary);

  // Throws InvalidArgument naming the first bad field (sizes, marker < square, known dictionary, enough markers).
  void Validate() const;
  // Inner-corner grid size: (cols, rows) for a chessboard, (squares_x - 1, squares_y - 1) for ChArUco.
  int GridCols() const;
  int GridRows() const;
  int CornerCount() const { return GridCols() * GridRows(); }
  // Every inner corner's board point, index = id (row-major, see above). Validates first.
  std::vector<Eigen::Vector3d> ObjectPoints() const;
  // The points of the given ids (each in [0, CornerCount())), e.g. a Detection's ids.
  std::vector<Eigen::Vector3d> ObjectPoints(const std::vector<int>& ids) const;
};

}  // namespace stereorig
