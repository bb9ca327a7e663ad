// The depth correction z_true = a + b z + c z^2: least-squares fit with robust rejection, the plane-view sample
// collection, and its application to depth images (depth_calibration.h).
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/eigen_decompositions.h"
#include "stereorig/core/error.h"
#include "stereorig/core/statistics.h"
#include "stereorig/depth/depth_calibration.h"

namespace stereorig {
namespace {

struct Solved {
  DepthCorrection correction;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

// Least squares over the kept samples. Depth is scaled by its mean first so the columns 1, z, z^2 are of one
// magnitude (the QR then loses no digits to units); the coefficients are scaled back.
Solved Solve(const double* zm, const double* zt, const std::vector<char>& keep, std::size_t used, int degree) {
  const int p = degree + 1;
  double mean = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) mean += zm[i];
  mean /= static_cast<double>(used);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(used), p);
  Eigen::VectorXd y(static_cast<Eigen::Index>(used));
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    const double s = zm[i] / mean;
    A(row, 0) = 1.0;
    A(row, 1) = s;
    if (degree == 2) A(row, 2) = s * s;
    y(row) = zt[i];
    ++row;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < p)
    throw CalibrationError("depth correction: the samples span too few distinct depths for a degree-" +
                           std::to_string(degree) + " model (views of the plane at more distances are needed)");
  const Eigen::VectorXd x = qr.solve(y);
  const double dof = static_cast<double>(used) - p;
  const double sigma2 = dof > 0 ? (A * x - y).squaredNorm() / dof : 0.0;
  const Eigen::MatrixXd AtA = A.transpose() * A;
  const Eigen::MatrixXd cov_scaled = sigma2 * AtA.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  Solved out;
  Eigen::Vector3d unscale(1.0, 1.0 / mean, 1.0 / (mean * mean));
  out.correction.a = x(0);
  out.correction.b = x(1) * unscale(1);
  out.correction.c = degree == 2 ? x(2) * unscale(2) : 0.0;
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < p; ++j) out.covariance(i, j) = cov_scaled(i, j) * unscale(i) * unscale(j);
  return out;
}

void CheckOptions(const DepthCorrectionOptions& o) {
  Require(o.degree == 1 || o.degree == 2, "degree", "1 (offset and scale) or 2 (plus a quadratic term)");
  Require(std::isfinite(o.reject_sigma) && o.reject_sigma >= 0, "reject_sigma",
          "a number of sigmas >= 0 (0: no rejection)");
  Require(o.max_rejection_passes >= 0, "max_rejection_passes", "a count >= 0");
}

// Fit with iterative rejection; `keep` marks the samples used at the end.
DepthCorrectionFit FitKept(const double* zm, const double* zt, std::size_t n, const DepthCorrectionOptions& o,
                           std::vector<char>* keep_out) {
  CheckOptions(o);
  const std::size_t need = static_cast<std::size_t>(o.degree) + 2;
  if (n < need)
    throw CalibrationError("depth correction: " + std::to_string(n) + " samples, at least " + std::to_string(need) +
                           " are needed for a degree-" + std::to_string(o.degree) + " model");
  std::vector<char> keep(n, 1);
  std::size_t used = n;
  Solved s = Solve(zm, zt, keep, used, o.degree);
  for (int pass = 0; o.reject_sigma > 0 && pass < o.max_rejection_passes; ++pass) {
    std::vector<double> r;
    r.reserve(used);
    for (std::size_t i = 0; i < n; ++i)
      if (keep[i]) r.push_back(zt[i] - s.correction(zm[i]));
    const double med = Median(r);
    for (double& v : r) v = std::abs(v - med);
    // 1.4826 MAD = sigma for Gaussian residuals; the floor keeps exact (noise-free) data from rejecting rounding.
    const double sigma = std::max(1.4826 * Median(r), 1e-9);
    std::size_t dropped = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (keep[i] && std::abs(zt[i] - s.correction(zm[i]) - med) > o.reject_sigma * sigma) {
        keep[i] = 0;
        ++dropped;
      }
    if (dropped == 0) break;
    used -= dropped;
    if (used < need) throw CalibrationError("depth correction: too few samples left after outlier rejection");
    s = Solve(zm, zt, keep, used, o.degree);
  }
  DepthCorrectionFit fit;
  fit.correction = s.correction;
  fit.covariance = s.covariance;
  fit.degree = o.degree;
  fit.samples = used;
  fit.rejected = n - used;
  double before = 0, after = 0;
  fit.z_min = std::numeric_limits<double>::infinity();
  fit.z_max = -fit.z_min;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    before += (zt[i] - zm[i]) * (zt[i] - zm[i]);
    const double e = zt[i] - s.correction(zm[i]);
    after += e * e;
    fit.z_min = std::min(fit.z_min, zm[i]);
    fit.z_max = std::max(fit.z_max, zm[i]);
  }
  fit.rms_before = std::sqrt(before / static_cast<double>(used));
  fit.rms_after = std::sqrt(after / static_cast<double>(used));
  if (keep_out) *keep_out = std::move(keep);
  return fit;
}

// Depth in metres at (x, y), or NaN for no value (0 / NaN / non-finite).
inline double DepthAt(const cv::Mat& d, int x, int y) {
  if (d.depth() == CV_16U) {
    const unsigned short v = d.at<unsigned short>(y, x);
    return v == 0 ? std::numeric_limits<double>::quiet_NaN() : v * 1e-3;
  }
  const float v = d.at<float>(y, x);
  return (std::isfinite(v) && v > 0) ? static_cast<double>(v) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

DepthCorrectionFit FitDepthCorrection(const double* z_measured, const double* z_true, std::size_t n,
                                      const DepthCorrectionOptions& options) {
  Require(n == 0 || (z_measured && z_true), "z_measured", "non-null arrays");
  for (std::size_t i = 0; i < n; ++i) {
    Require(std::isfinite(z_measured[i]) && z_measured[i] > 0, "z_measured",
            "finite, positive depths in metres (sample " + std::to_string(i) + ")");
    Require(std::isfinite(z_true[i]) && z_true[i] > 0, "z_true",
            "finite, positive depths in metres (sample " + std::to_string(i) + ")");
  }
  return FitKept(z_measured, z_true, n, options, nullptr);
}

DepthCorrectionFit FitDepthCorrectionFromPlanes(const std::vector<PlaneView>& views, const CameraModel& ir,
                                                const Eigen::Vector2d& depth_offset,
                                                const DepthCorrectionOptions& options) {
  CheckOptions(options);
  Require(!views.empty(), "views", "at least one plane view");
  Require(depth_offset.allFinite(), "depth_offset", "finite (dx, dy) pixels");
  const int w = ir.width(), h = ir.height();
  Require(w > 0 && h > 0, "ir", "a camera with an image size");
  for (std::size_t v = 0; v < views.size(); ++v) {
    const std::string name = "views[" + std::to_string(v) + "]";
    const PlaneView& pv = views[v];
    Require(!pv.depth.empty() && pv.depth.channels() == 1 && (pv.depth.depth() == CV_16U || pv.depth.depth() == CV_32F),
            (name + ".depth").c_str(), "a one-channel uint16 (mm) or float32 (m) depth image");
    Require(pv.depth.cols == w && pv.depth.rows == h, (name + ".depth").c_str(),
            "the camera's size " + std::to_string(w) + "x" + std::to_string(h) + ", got " +
                std::to_string(pv.depth.cols) + "x" + std::to_string(pv.depth.rows));
    Require(pv.region_min.allFinite() && pv.region_max.allFinite() && (pv.region_max - pv.region_min).minCoeff() > 0,
            (name + ".region").c_str(), "a board-frame rectangle with region_min < region_max (metres)");
    Require(pv.ir_from_board.R.allFinite() && pv.ir_from_board.t.allFinite(), (name + ".ir_from_board").c_str(),
            "a finite pose");
  }
  // Rays of every depth pixel, once: the depth camera is the IR camera shifted by depth_offset.
  DepthCameraCalibration shift;
  shift.ir = ir;
  shift.depth_offset = depth_offset;
  const CameraModel depth_camera = shift.DepthModel();
  std::vector<double> pixels(2 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int y = 0, k = 0; y < h; ++y)
    for (int x = 0; x < w; ++x, ++k) {
      pixels[2 * static_cast<std::size_t>(k)] = x;
      pixels[2 * static_cast<std::size_t>(k) + 1] = y;
    }
  std::vector<double> rays(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  depth_camera.UnprojectMany(pixels.data(), pixels.size() / 2, rays.data());

  std::vector<double> zm, zt;
  std::vector<std::size_t> view_of;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const PlaneView& pv = views[v];
    const Eigen::Vector3d normal = pv.ir_from_board.R.col(2);
    const double offset = normal.dot(pv.ir_from_board.t);  // plane: normal . p = offset
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double z = DepthAt(pv.depth, x, y);
        if (!std::isfinite(z)) continue;
        const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        const Eigen::Vector3d ray(rays[3 * k], rays[3 * k + 1], rays[3 * k + 2]);
        if (!ray.allFinite()) continue;
        const double den = normal.dot(ray);
        if (std::abs(den) < 1e-12) continue;
        const double s = offset / den;  // ray has z = 1, so s is the plane's Z along it
        if (!(s > 0)) continue;
        const Eigen::Vector3d q = pv.ir_from_board.R.transpose() * (s * ray - pv.ir_from_board.t);
        if (q.x() < pv.region_min.x() || q.x() > pv.region_max.x() || q.y() < pv.region_min.y() ||
            q.y() > pv.region_max.y())
          continue;
        zm.push_back(z);
        zt.push_back(s);
        view_of.push_back(v);
      }
  }
  if (zm.empty())
    throw CalibrationError(
        "depth correction: no valid depth pixel lies on a board region in any view (check the "
        "poses, the depth images and depth_offset)");
  std::vector<char> keep;
  DepthCorrectionFit fit = FitKept(zm.data(), zt.data(), zm.size(), options, &keep);
  const std::size_t nv = views.size();
  fit.view_samples.assign(nv, 0);
  fit.view_bias_before.assign(nv, 0.0);
  fit.view_bias_after.assign(nv, 0.0);
  fit.view_rms_after.assign(nv, 0.0);
  std::vector<std::vector<double>> distances(nv);
  for (std::size_t i = 0; i < zm.size(); ++i) {
    if (!keep[i]) continue;
    const std::size_t v = view_of[i];
    const double e = zt[i] - fit.correction(zm[i]);
    ++fit.view_samples[v];
    fit.view_bias_before[v] += zt[i] - zm[i];
    fit.view_bias_after[v] += e;
    fit.view_rms_after[v] += e * e;
    distances[v].push_back(zt[i]);
  }
  fit.view_distance.assign(nv, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t v = 0; v < nv; ++v) {
    const double count = static_cast<double>(fit.view_samples[v]);
    if (count == 0) {
      fit.view_bias_before[v] = fit.view_bias_after[v] = fit.view_rms_after[v] =
          std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    fit.view_bias_before[v] /= count;
    fit.view_bias_after[v] /= count;
    fit.view_rms_after[v] = std::sqrt(fit.view_rms_after[v] / count);
    fit.view_distance[v] = Median(distances[v]);
  }
  return fit;
}

cv::Mat ApplyDepthCorrection(const cv::Mat& depth, const DepthCorrection& correction) {
  Require(!depth.empty() && depth.channels() == 1 && (depth.depth() == CV_16U || depth.depth() == CV_32F), "depth",
          "a one-channel uint16 (mm) or float32 (m) depth image");
  Require(std::isfinite(correction.a) && std::isfinite(correction.b) && std::isfinite(correction.c), "correction",
          "finite coefficients");
  cv::Mat out(depth.size(), depth.type());
  const DepthCorrection f = correction;
  if (depth.depth() == CV_16U) {
    cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        const unsigned short* in = depth.ptr<unsigned short>(y);
        unsigned short* o = out.ptr<unsigned short>(y);
        for (int x = 0; x < depth.cols; ++x) {
          if (in[x] == 0) {
            o[x] = 0;
            continue;
          }
          const double mm = 1000.0 * f(in[x] * 1e-3);
          o[x] = !(mm >= 0.5) ? 0 : static_cast<unsigned short>(std::min(65535.0, std::round(mm)));
        }
      }
    });
  } else {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        const float* in = depth.ptr<float>(y);
        float* o = out.ptr<float>(y);
        for (int x = 0; x < depth.cols; ++x) {
          const float z = in[x];
          if (!(std::isfinite(z) && z > 0)) {
            o[x] = nan;
            continue;
          }
          const double c = f(static_cast<double>(z));
          o[x] = c > 0 ? static_cast<float>(c) : nan;
        }
      }
    });
  }
  return out;
}

CameraModel DepthCameraCalibration::DepthModel() const {
  std::vector<double> p = ir.params();
  p[2] += depth_offset.x();
  p[3] += depth_offset.y();
  CameraModel m(ir.model(), ir.width(), ir.height(), p);
  m.name = ir.name.empty() ? std::string("depth") : ir.name + "_depth";
  return m;
}

}  // namespace stereorig
