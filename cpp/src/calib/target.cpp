#include "stereorig/calib/target.h"

#include <opencv2/aruco/dictionary.hpp>

#include <cmath>
#include <utility>

#include "aruco_dictionary.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace calib_internal {
namespace {

struct NamedDictionary {
  const char* name;
  int id;
};

const NamedDictionary kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

}  // namespace

int ArucoDictionaryId(const std::string& name) {
  for (const auto& d : kDictionaries)
    if (name == d.name) return d.id;
  return -1;
}

int ArucoDictionarySize(const std::string& name) {
  const int id = ArucoDictionaryId(name);
  if (id < 0) return 0;
  return cv::aruco::getPredefinedDictionary(id)->bytesList.rows;
}

std::string ArucoDictionaryNames() {
  std::string names;
  for (const auto& d : kDictionaries) names += (names.empty() ? "" : ", ") + std::string(d.name);
  return names;
}

}  // namespace calib_internal

Target Target::Chessboard(int cols, int rows, double square) {
  Target t;
  t.kind = TargetKind::kChessboard;
  t.cols = cols;
  t.rows = rows;
  t.square = square;
  t.Validate();
  return t;
}

Target Target::Charuco(int squares_x, int squares_y, double square, double marker, const std::string& dictionary) {
  Target t;
  t.kind = TargetKind::kCharuco;
  t.squares_x = squares_x;
  t.squares_y = squares_y;
  t.square = square;
  t.marker = marker;
  t.dictionary = dictionary;
  t.cols = squares_x - 1;
  t.rows = squares_y - 1;
  t.Validate();
  return t;
}

void Target::Validate() const {
  Require(std::isfinite(square) && square > 0.0, "target.square", "a finite side length > 0 (metres)");
  if (kind == TargetKind::kChessboard) {
    // OpenCV's corner finder needs at least 3 inner corners per direction (it fails with "-211" below that);
    // 1000 x 1000 is far beyond any printed board.
    Require(cols >= 3 && rows >= 3 && cols <= 1000 && rows <= 1000, "target.cols/rows",
            "3 to 1000 inner corners per direction, got " + std::to_string(cols) + " x " + std::to_string(rows));
    return;
  }
  Require(kind == TargetKind::kCharuco, "target.kind", "chessboard or charuco");
  Require(squares_x >= 3 && squares_y >= 3, "target.squares_x/squares_y",
          "at least 3 x 3 squares for a ChArUco board, got " + std::to_string(squares_x) + " x " +
              std::to_string(squares_y));
  Require(std::isfinite(marker) && marker > 0.0 && marker < square, "target.marker",
          "a marker side > 0 and smaller than the square side");
  Require((cols == 0 && rows == 0) || (cols == squares_x - 1 && rows == squares_y - 1), "target.cols/rows",
          "the inner-corner grid of a ChArUco board: (squares_x - 1) x (squares_y - 1), or 0 to derive it");
  const int dictionary_size = calib_internal::ArucoDictionarySize(dictionary);
  Require(dictionary_size > 0, "target.dictionary",
          "an OpenCV aruco dictionary name (" + calib_internal::ArucoDictionaryNames() + "), got '" + dictionary + "'");
  // ChArUco puts a marker in every other square: (squares_x * squares_y) / 2 of them.
  const int markers_needed = squares_x * squares_y / 2;
  Require(markers_needed <= dictionary_size, "target.dictionary",
          dictionary + " holds " + std::to_string(dictionary_size) + " markers, the board needs " +
              std::to_string(markers_needed));
}

int Target::GridCols() const { return kind == TargetKind::kCharuco ? squares_x - 1 : cols; }
int Target::GridRows() const { return kind == TargetKind::kCharuco ? squares_y - 1 : rows; }

std::vector<Eigen::Vector3d> Target::ObjectPoints() const {
  Validate();
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<size_t>(CornerCount()));
  for (int r = 0; r < GridRows(); ++r)
    for (int c = 0; c < GridCols(); ++c) points.emplace_back(c * square, r * square, 0.0);
  return points;
}

std::vector<Eigen::Vector3d> Target::ObjectPoints(const std::vector<int>& ids) const {
  Validate();
  std::vector<Eigen::Vector3d> points;
  points.reserve(ids.size());
  for (int id : ids) {
    Require(id >= 0 && id < CornerCount(), "ids",
            "corner ids in [0, " + std::to_string(CornerCount()) + "), got " + std::to_string(id));
    points.emplace_back((id % GridCols()) * square, (id / GridCols()) * square, 0.0);
  }
  return points;
}

}  // namespace stereorig
