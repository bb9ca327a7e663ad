// Sub-pixel refinement of chessboard corners.
//
// kSymmetry (the one the library uses): near an X-corner, the pattern is point-symmetric about the corner,
// I(p + d) = I(p - d). This stays exact under any perspective (lines through p map to lines through p, and
// opposite quadrants have the same colour) and under any point-symmetric blur (lens, defocus, our own
// Gaussian pre-filter), so minimising sum_d w(d) (I(p+d) - I(p-d))^2 has no bias from perspective or blur;
// only lens curvature inside the window and neighbouring corners break the symmetry, and the window radius
// (chosen from the local square size) keeps those out. Every pixel of the window contributes, not only the
// edge pixels that cornerSubPix's gradient-orthogonality condition weights.
//
// Measured (bench_detect, test_detect): through cv::calibrateCamera on OpenCV's left/right sample sets the
// calibration RMS is 0.152 / 0.150 px against 0.183 / 0.188 for cornerSubPix (7,7). Residual bias is the
// pixel locking of interpolating a sampled edge: <= 0.024 px (blur 0.7 px) and 0.012 px (blur 1.2 px) at the
// worst sub-pixel phase, zero on average over phases, against 0.063 / 0.034 px for cornerSubPix. Tried and
// rejected on the real sets: Catmull-Rom samples (no gain), a Gaussian pre-filter (0.8 px: +0.001-0.002 px
// RMS), a bent reflection with 6 extra unknowns for lens curvature (+0.007 px), a window sigma of 0.35 or
// 0.7 x radius instead of 0.5, and the iterated saddle-point fit (0.196 px).
#include "corner_refine.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "stereorig/image/color.h"

namespace stereorig::calib_internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bilinear sample of a CV_32F image; the caller guarantees 0 <= x < cols - 1, 0 <= y < rows - 1.
inline float Bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = m.ptr<float>(y0) + x0;
  const float* r1 = m.ptr<float>(y0 + 1) + x0;
  return (1.f - fy) * ((1.f - fx) * r0[0] + fx * r0[1]) + fy * ((1.f - fx) * r1[0] + fx * r1[1]);
}

inline bool Inside(const cv::Mat& m, double x, double y, double margin) {
  return x >= margin && y >= margin && x < m.cols - 1 - margin && y < m.rows - 1 - margin;
}

// Gauss-Newton on the point-reflection residuals. Offsets d are integer vectors of one half plane
// (d and -d give the same residual), weighted by a Gaussian of sigma radius / 2, cut at the radius.
bool RefineSymmetry(const RefineImage& img, Eigen::Vector2d& p, double radius, const RefineSettings& s, double* sigma) {
  const Eigen::Vector2d start = p;
  for (int it = 0; it < s.max_iterations; ++it) {
    // Near the image edge the window shrinks to what the image holds (partial boards reach the edge).
    const double border = std::min({p.x(), p.y(), img.smooth.cols - 2.0 - p.x(), img.smooth.rows - 2.0 - p.y()});
    const double r_eff = std::min(radius, border - 1.0);
    if (!(r_eff >= 1.5)) return false;
    const int n = static_cast<int>(std::floor(r_eff));
    const double sw = s.sigma_ratio * r_eff;
    const double inv2s2 = 1.0 / (2.0 * sw * sw);
    Eigen::Matrix2d H = Eigen::Matrix2d::Zero(), H2 = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    double wr2 = 0.0, wsum = 0.0;
    for (int j = 0; j <= n; ++j) {
      for (int i = -n; i <= n; ++i) {
        if (j == 0 && i <= 0) continue;
        const int rr = i * i + j * j;
        if (rr > r_eff * r_eff) continue;
        const double w = std::exp(-rr * inv2s2);
        const double ax = p.x() + i, ay = p.y() + j, bx = p.x() - i, by = p.y() - j;
        const double r = Bilinear(img.smooth, ax, ay) - Bilinear(img.smooth, bx, by);
        const Eigen::Vector2d J(Bilinear(img.gx, ax, ay) - Bilinear(img.gx, bx, by),
                                Bilinear(img.gy, ax, ay) - Bilinear(img.gy, bx, by));
        H += w * J * J.transpose();
        H2 += w * w * J * J.transpose();
        g += w * J * r;
        wr2 += w * r * r;
        wsum += w;
      }
    }
    const double det = H.determinant();
    if (!(det > 1e-12 * H.trace() * H.trace())) return false;
    const Eigen::Matrix2d Hinv = H.inverse();
    Eigen::Vector2d step = -Hinv * g;
    const double len = step.norm();
    if (len > 1.0) step *= 1.0 / len;  // trust region: at most one pixel per iteration
    p += step;
    if ((p - start).norm() > radius) return false;
    if (sigma) {
      // Sandwich covariance with the residual variance; each residual is the difference of two samples.
      const double var_r = wr2 / std::max(wsum, 1e-12);
      const Eigen::Matrix2d cov = var_r * Hinv * H2 * Hinv;
      *sigma = std::sqrt(std::max(0.0, cov.trace() / 2.0));
    }
    if (step.norm() < s.tolerance) return true;
  }
  return true;
}

// Iterated saddle of a weighted quadratic fitted to a patch smoothed with sigma radius / 3.
bool RefineSaddle(const RefineImage& img, Eigen::Vector2d& p, double radius, const RefineSettings& s) {
  const Eigen::Vector2d start = p;
  const int n = static_cast<int>(std::ceil(radius));
  const int pad = n + static_cast<int>(std::ceil(radius)) + 2;
  for (int it = 0; it < s.max_iterations; ++it) {
    const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
    if (cx - pad < 0 || cy - pad < 0 || cx + pad >= img.raw.cols || cy + pad >= img.raw.rows) return false;
    cv::Mat patch;
    cv::GaussianBlur(img.raw(cv::Rect(cx - pad, cy - pad, 2 * pad + 1, 2 * pad + 1)), patch, cv::Size(0, 0),
                     std::max(1.0, radius / 3.0));
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    const double sw = radius / 2.0;
    for (int j = -n; j <= n; ++j) {
      for (int i = -n; i <= n; ++i) {
        const double x = cx + i - p.x(), y = cy + j - p.y();
        if (x * x + y * y > radius * radius) continue;
        const double w = std::exp(-(x * x + y * y) / (2 * sw * sw));
        Eigen::Matrix<double, 6, 1> f;
        f << x * x, x * y, y * y, x, y, 1.0;
        A += w * f * f.transpose();
        b += w * f * patch.at<float>(pad + j, pad + i);
      }
    }
    const Eigen::Matrix<double, 6, 1> c = A.ldlt().solve(b);
    Eigen::Matrix2d Q;
    Q << 2 * c(0), c(1), c(1), 2 * c(2);
    if (!(Q.determinant() < 0)) return false;  // not a saddle
    Eigen::Vector2d step = -Q.inverse() * Eigen::Vector2d(c(3), c(4));
    if (step.norm() > 1.0) step.normalize();
    p += step;
    if ((p - start).norm() > radius) return false;
    if (step.norm() < s.tolerance) return true;
  }
  return true;
}

}  // namespace

cv::Mat ToGreyFloat(const cv::Mat& image) {
  const cv::Mat grey = RgbToGray(image);
  cv::Mat out;
  const double scale = grey.depth() == CV_16U ? 255.0 / 65535.0 : 1.0;
  grey.convertTo(out, CV_32F, scale);
  return out;
}

RefineImage PrepareRefineImage(const cv::Mat& grey32, double presmooth_sigma) {
  RefineImage img;
  img.raw = grey32;
  if (presmooth_sigma > 0.0)
    cv::GaussianBlur(grey32, img.smooth, cv::Size(0, 0), presmooth_sigma, presmooth_sigma, cv::BORDER_REFLECT);
  else
    img.smooth = grey32.clone();
  // Central differences: the derivative the bilinear residual sees, up to interpolation.
  const cv::Mat kx = (cv::Mat_<float>(1, 3) << -0.5f, 0.f, 0.5f);
  cv::filter2D(img.smooth, img.gx, CV_32F, kx, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  cv::filter2D(img.smooth, img.gy, CV_32F, kx.t(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return img;
}

std::vector<double> Refine(const RefineImage& image, std::vector<Eigen::Vector2d>& points,
                           const std::vector<double>& radius, const RefineSettings& settings) {
  std::vector<double> sigma(points.size(), kNaN);
  if (settings.method == RefineMethod::kCornerSubPix) {
    for (size_t k = 0; k < points.size(); ++k) {
      const int w = std::max(2, static_cast<int>(std::lround(radius[k])));
      std::vector<cv::Point2f> one{cv::Point2f(static_cast<float>(points[k].x()), static_cast<float>(points[k].y()))};
      if (!Inside(image.raw, one[0].x, one[0].y, w + 2.0)) continue;
      cv::cornerSubPix(image.raw, one, cv::Size(w, w), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, settings.max_iterations,
                                        settings.tolerance));
      points[k] = Eigen::Vector2d(one[0].x, one[0].y);
    }
    return sigma;
  }
  for (size_t k = 0; k < points.size(); ++k) {
    Eigen::Vector2d p = points[k];
    double s = kNaN;
    bool ok = settings.method == RefineMethod::kSymmetry ? RefineSymmetry(image, p, radius[k], settings, &s)
                                                         : RefineSaddle(image, p, radius[k], settings);
    if (!ok && settings.method == RefineMethod::kSymmetry) {
      // A window that slid away (clutter, a neighbour's edge) often converges when it is smaller.
      p = points[k];
      ok = RefineSymmetry(image, p, 0.5 * radius[k], settings, &s);
    }
    if (ok) {
      points[k] = p;
      sigma[k] = s;
    }
  }
  return sigma;
}

}  // namespace stereorig::calib_internal
