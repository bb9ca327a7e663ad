#include "grid_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/eigen_decompositions.h"

namespace stereorig::calib_internal {
namespace {

constexpr double kNoMeasurement = std::numeric_limits<double>::quiet_NaN();

double Intensity(const cv::Mat& grey, const Eigen::Vector2d& p) {
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
  if (x < 1 || y < 1 || x >= grey.cols - 1 || y >= grey.rows - 1) return kNoMeasurement;
  cv::Mat patch;
  grey(cv::Rect(x - 1, y - 1, 3, 3)).convertTo(patch, CV_64F);
  return cv::mean(patch)[0];
}

}  // namespace

std::vector<double> LocalSquareSize(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& ids, int cols,
                                    int rows) {
  std::map<int, size_t> index;
  for (size_t k = 0; k < ids.size(); ++k) index[ids[k]] = k;
  std::vector<double> size(points.size(), kNoMeasurement);
  for (size_t k = 0; k < points.size(); ++k) {
    const int r = ids[k] / cols, c = ids[k] % cols;
    double best = std::numeric_limits<double>::infinity();
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if ((dr == 0 && dc == 0) || r + dr < 0 || r + dr >= rows || c + dc < 0 || c + dc >= cols) continue;
        const auto it = index.find((r + dr) * cols + c + dc);
        if (it != index.end()) best = std::min(best, (points[it->second] - points[k]).norm());
      }
    if (!std::isfinite(best))
      for (size_t m = 0; m < points.size(); ++m)
        if (m != k) best = std::min(best, (points[m] - points[k]).norm());
    if (std::isfinite(best)) size[k] = best;
  }
  return size;
}

double GridResidual(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& ids, int cols, int rows) {
  std::map<int, size_t> index;
  for (size_t k = 0; k < ids.size(); ++k) index[ids[k]] = k;
  auto monomials = [](double c, double r) {
    Eigen::Matrix<double, 1, 10> m;
    m << 1, c, r, c * c, c * r, r * r, c * c * c, c * c * r, c * r * r, r * r * r;
    return m;
  };
  double sum = 0.0;
  int count = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    const int r = ids[k] / cols, c = ids[k] % cols;
    std::vector<Eigen::Matrix<double, 1, 10>> rows_a;
    std::vector<Eigen::Vector2d> rhs;
    for (int dr = -2; dr <= 2; ++dr)
      for (int dc = -2; dc <= 2; ++dc) {
        if ((dr == 0 && dc == 0) || r + dr < 0 || r + dr >= rows || c + dc < 0 || c + dc >= cols) continue;
        const auto it = index.find((r + dr) * cols + c + dc);
        if (it == index.end()) continue;
        rows_a.push_back(monomials(dc, dr));
        rhs.push_back(points[it->second] - points[k]);  // relative: keeps the fit well conditioned
      }
    if (rows_a.size() < 14) continue;
    Eigen::MatrixXd A(rows_a.size(), 10);
    Eigen::MatrixXd B(rows_a.size(), 2);
    for (size_t i = 0; i < rows_a.size(); ++i) {
      A.row(static_cast<Eigen::Index>(i)) = rows_a[i];
      B.row(static_cast<Eigen::Index>(i)) = rhs[i].transpose();
    }
    const Eigen::MatrixXd coef = A.colPivHouseholderQr().solve(B);
    // The fit's value at the corner itself (monomials (0, 0) = constant term) against 0 (the corner).
    sum += coef.row(0).squaredNorm();
    ++count;
  }
  return count ? std::sqrt(sum / count) : kNoMeasurement;
}

std::vector<Eigen::Vector2d> CanonicalChessboardOrder(const std::vector<Eigen::Vector2d>& points, int cols, int rows,
                                                      const cv::Mat& grey, std::string* note) {
  struct Candidate {
    std::vector<Eigen::Vector2d> pts;
    int c, r;  // grid size in this order
  };
  // The grid symmetries that keep the pattern size: flips of rows / cols, and transposes when square.
  std::vector<Candidate> candidates;
  for (int transpose = 0; transpose < (cols == rows ? 2 : 1); ++transpose)
    for (int flip_r = 0; flip_r < 2; ++flip_r)
      for (int flip_c = 0; flip_c < 2; ++flip_c) {
        Candidate cand{std::vector<Eigen::Vector2d>(points.size()), cols, rows};
        for (int r = 0; r < rows; ++r)
          for (int c = 0; c < cols; ++c) {
            int sr = flip_r ? rows - 1 - r : r, sc = flip_c ? cols - 1 - c : c;
            if (transpose) std::swap(sr, sc);
            cand.pts[r * cols + c] = points[sr * cols + sc];
          }
        candidates.push_back(std::move(cand));
      }
  // 1. handedness
  std::vector<Candidate> handed;
  for (auto& cand : candidates) {
    Eigen::Vector2d dcol = cand.pts[cols - 1] - cand.pts[0] + cand.pts[rows * cols - 1] - cand.pts[(rows - 1) * cols];
    Eigen::Vector2d drow = cand.pts[(rows - 1) * cols] - cand.pts[0] + cand.pts[rows * cols - 1] - cand.pts[cols - 1];
    if (dcol.x() * drow.y() - dcol.y() * drow.x() > 0) handed.push_back(std::move(cand));
  }
  if (handed.empty()) handed = candidates;  // degenerate (collinear) grid: keep all, rule 3 decides
  // 2. colour parity: mean of even-parity inner squares minus odd ones, negative when square (0, 0) is dark.
  auto parity = [&](const std::vector<Eigen::Vector2d>& pts) {
    double even = 0, odd = 0;
    int ne = 0, no = 0;
    for (int r = 0; r + 1 < rows; ++r)
      for (int c = 0; c + 1 < cols; ++c) {
        const Eigen::Vector2d centre =
            0.25 * (pts[r * cols + c] + pts[r * cols + c + 1] + pts[(r + 1) * cols + c] + pts[(r + 1) * cols + c + 1]);
        const double v = Intensity(grey, centre);
        if (!std::isfinite(v)) continue;
        if ((r + c) % 2 == 0) {
          even += v;
          ++ne;
        } else {
          odd += v;
          ++no;
        }
      }
    if (ne == 0) return kNoMeasurement;
    // A single inner square (2 x 2 corners): compare with its own mean neighbourhood is impossible; no == 0.
    return no == 0 ? kNoMeasurement : even / ne - odd / no;
  };
  std::vector<Candidate> coloured;
  for (auto& cand : handed) {
    const double p = parity(cand.pts);
    if (std::isfinite(p) && p < 0) coloured.push_back(cand);
  }
  // Parity cannot tell apart candidates that have the same value; it only helps if it removed some.
  std::vector<Candidate>& left = (!coloured.empty() && coloured.size() < handed.size()) ? coloured : handed;
  // 3. the rest: corner 0 nearest the image top-left
  size_t best = 0;
  for (size_t k = 1; k < left.size(); ++k)
    if (left[k].pts[0].sum() < left[best].pts[0].sum()) best = k;
  if (note && left.size() > 1)
    *note = "symmetric board (" + std::to_string(cols) + "x" + std::to_string(rows) +
            " inner corners): origin chosen as the corner nearest the image top-left; use cols + rows odd for an "
            "unambiguous origin";
  return left[best].pts;
}

}  // namespace stereorig::calib_internal
