// IrTo8Bit: the percentile stretch that makes dim 10-bit IR frames detectable (depth_calibration.h).
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "stereorig/core/error.h"
#include "stereorig/depth/depth_calibration.h"

namespace stereorig {
namespace {

// Value below which `fraction` of the counts of an integer histogram lie.
double HistogramQuantile(const std::vector<std::size_t>& hist, std::size_t total, double fraction) {
  const double target = fraction * static_cast<double>(total);
  std::size_t sum = 0;
  for (std::size_t v = 0; v < hist.size(); ++v) {
    sum += hist[v];
    if (static_cast<double>(sum) >= target && sum > 0) return static_cast<double>(v);
  }
  return static_cast<double>(hist.size() - 1);
}

template <typename T>
void IntegerRange(const cv::Mat& ir, double low, double high, double* lo, double* hi) {
  std::vector<std::size_t> hist(std::size_t{1} << (8 * sizeof(T)), 0);
  for (int y = 0; y < ir.rows; ++y) {
    const T* row = ir.ptr<T>(y);
    for (int x = 0; x < ir.cols; ++x) ++hist[row[x]];
  }
  const std::size_t total = ir.total();
  *lo = HistogramQuantile(hist, total, low / 100.0);
  *hi = HistogramQuantile(hist, total, high / 100.0);
}

void FloatRange(const cv::Mat& ir, double low, double high, double* lo, double* hi) {
  std::vector<float> v;
  v.reserve(ir.total());
  for (int y = 0; y < ir.rows; ++y) {
    const float* row = ir.ptr<float>(y);
    for (int x = 0; x < ir.cols; ++x)
      if (std::isfinite(row[x])) v.push_back(row[x]);
  }
  if (v.empty()) {
    *lo = *hi = 0;
    return;
  }
  auto at = [&](double fraction) {
    // The smallest value with at least fraction * n values at or below it, as HistogramQuantile.
    const double rank = std::ceil(fraction * static_cast<double>(v.size())) - 1.0;
    const auto k = static_cast<std::ptrdiff_t>(std::clamp(rank, 0.0, static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return static_cast<double>(v[static_cast<std::size_t>(k)]);
  };
  *lo = at(low / 100.0);
  *hi = at(high / 100.0);
}

}  // namespace

cv::Mat IrTo8Bit(const cv::Mat& ir, double low_percent, double high_percent) {
  Require(!ir.empty(), "ir", "a non-empty image");
  Require(ir.channels() == 1 && (ir.depth() == CV_8U || ir.depth() == CV_16U || ir.depth() == CV_32F), "ir",
          "a one-channel uint8, uint16 or float32 image");
  Require(std::isfinite(low_percent) && std::isfinite(high_percent) && low_percent >= 0 && high_percent <= 100 &&
              low_percent < high_percent,
          "low_percent", "percentiles with 0 <= low_percent < high_percent <= 100");
  double lo = 0, hi = 0;
  if (ir.depth() == CV_8U)
    IntegerRange<unsigned char>(ir, low_percent, high_percent, &lo, &hi);
  else if (ir.depth() == CV_16U)
    IntegerRange<unsigned short>(ir, low_percent, high_percent, &lo, &hi);
  else
    FloatRange(ir, low_percent, high_percent, &lo, &hi);
  cv::Mat out(ir.size(), CV_8U, cv::Scalar(0));
  if (!(hi > lo)) return out;  // flat (or all non-finite): nothing to stretch
  const double scale = 255.0 / (hi - lo);
  // NaN maps to 0 (convertTo saturates it there); values outside the percentiles clip to 0 / 255.
  ir.convertTo(out, CV_8U, scale, -lo * scale);
  return out;
}

}  // namespace stereorig
