#include "stereo/match_common.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "stereorig/core/error.h"

namespace stereorig::stereo_detail {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string Describe(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " " + cv::typeToString(m.type());
}
}  // namespace

void CheckMatchOptions(const StereoMatchOptions& o) {
  Require(o.num_disparities >= 1 && o.num_disparities <= 4096, "num_disparities",
          "expected 1..4096, got " + std::to_string(o.num_disparities));
  Require(o.min_disparity > -65536 && o.min_disparity < 65536, "min_disparity",
          "expected |min_disparity| < 65536, got " + std::to_string(o.min_disparity));
  Require(std::isfinite(o.uniqueness) && o.uniqueness >= 0 && o.uniqueness < 1, "uniqueness",
          "expected a number in [0, 1), got " + std::to_string(o.uniqueness));
  Require(!std::isnan(o.lr_check), "lr_check", "expected a number (< 0 turns the check off), got NaN");
  Require(o.speckle_size >= 0, "speckle_size", "expected >= 0, got " + std::to_string(o.speckle_size));
  Require(std::isfinite(o.speckle_range) && o.speckle_range >= 0, "speckle_range",
          "expected a finite number >= 0, got " + std::to_string(o.speckle_range));
  Require(o.num_threads >= 0, "num_threads", "expected >= 0 (0 = all), got " + std::to_string(o.num_threads));
  (void)sgm::GetKernels(o.simd);  // throws naming "simd"
}

void CheckPair(const cv::Mat& left, const cv::Mat& right, const StereoMatchOptions& o) {
  Require(!left.empty(), "left", "expected a non-empty image");
  Require(!right.empty(), "right", "expected a non-empty image");
  Require(left.dims == 2 && (left.depth() == CV_8U || left.depth() == CV_16U) &&
              (left.channels() == 1 || left.channels() == 3),
          "left", "expected a CV_8U or CV_16U image with 1 or 3 channels, got " + Describe(left));
  Require(right.size() == left.size() && right.type() == left.type(), "right",
          "expected the size and type of left (" + Describe(left) + "), got " + Describe(right));
  Require(left.cols <= 32767 && left.rows <= 1 << 20, "left", "expected at most 32767 columns, got " + Describe(left));
  // Some left pixel x must have a right pixel x - d inside the image.
  const long lo = o.min_disparity, hi = static_cast<long>(o.min_disparity) + o.num_disparities - 1;
  Require(lo <= left.cols - 1 && hi >= -(left.cols - 1), "min_disparity",
          "the range [" + std::to_string(lo) + ", " + std::to_string(hi) + "] leaves no possible match in a " +
              std::to_string(left.cols) + "-pixel-wide image");
}

cv::Mat ToGrey16(const cv::Mat& image) {
  cv::Mat out(image.size(), CV_16UC1);
  for (int y = 0; y < image.rows; ++y) {
    uint16_t* o = out.ptr<uint16_t>(y);
    if (image.depth() == CV_8U) {
      const uint8_t* p = image.ptr<uint8_t>(y);
      if (image.channels() == 1) {
        std::copy(p, p + image.cols, o);
      } else {
        for (int x = 0; x < image.cols; ++x, p += 3) o[x] = static_cast<uint16_t>((77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8);
      }
    } else {
      const uint16_t* p = image.ptr<uint16_t>(y);
      if (image.channels() == 1) {
        std::copy(p, p + image.cols, o);
      } else {
        for (int x = 0; x < image.cols; ++x, p += 3)
          o[x] = static_cast<uint16_t>((77u * p[0] + 150u * p[1] + 29u * p[2] + 128u) >> 8);
      }
    }
  }
  return out;
}

int Grey8Shift(const cv::Mat& a, const cv::Mat& b, int depth) {
  if (depth == CV_8U) return 0;
  double ma = 0, mb = 0;
  cv::minMaxLoc(a, nullptr, &ma);
  cv::minMaxLoc(b, nullptr, &mb);
  int top = static_cast<int>(std::max(ma, mb));
  int bits = 0;
  while (top > 0) {
    ++bits;
    top >>= 1;
  }
  return std::max(0, bits - 8);
}

cv::Mat ToGrey8(const cv::Mat& grey16, int shift) {
  cv::Mat out(grey16.size(), CV_8UC1);
  for (int y = 0; y < grey16.rows; ++y) {
    const uint16_t* p = grey16.ptr<uint16_t>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < grey16.cols; ++x) o[x] = static_cast<uint8_t>(std::min(255, p[x] >> shift));
  }
  return out;
}

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

void ParallelFor(int n, int threads, const std::function<void(int)>& fn) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  auto worker = [&] {
    for (int i; (i = next.fetch_add(1)) < n;) {
      if (failed) return;
      try {
        fn(i);
      } catch (...) {
        if (!failed.exchange(true)) error = std::current_exception();
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

float RefineSubpixel(const cv::Mat& grey_left, const cv::Mat& grey_right, int x, int y, int disparity) {
  // One Gauss-Newton step of  min_delta sum_window (L(u) - R(u - disparity - delta))^2  from delta = 0, with
  // the symmetric gradient (L' + R') / 2, which makes the single step accurate to second order:
  //   delta = -sum (L - R) g / sum g^2,  g = (L' + R') / 2  (five-point differences, integer sums).
  // Intensities vary continuously with a sub-pixel shift, unlike census bits, so this does not lock onto whole
  // pixels. Window coordinates are clamped to the images; integer sums make it exact on every path.
  const int w = grey_left.cols, h = grey_left.rows;
  const int r = kSubpixelRadius;
  int64_t num = 0, den = 0;
  const bool inside = x - r - 2 >= 0 && x + r + 2 < w && x - disparity - r - 2 >= 0 && x - disparity + r + 2 < w;
  for (int dy = -kSubpixelRows; dy <= kSubpixelRows; ++dy) {
    const int v = std::clamp(y + dy, 0, h - 1);
    const uint8_t* l = grey_left.ptr<uint8_t>(v);
    const uint8_t* rr = grey_right.ptr<uint8_t>(v);
    int sum_eg = 0, sum_gg = 0;
    if (inside) {
      const uint8_t* lc = l + x;
      const uint8_t* rc = rr + x - disparity;
      for (int dx = -r; dx <= r; ++dx) {
        const int g = 8 * (lc[dx + 1] - lc[dx - 1]) - (lc[dx + 2] - lc[dx - 2]) + 8 * (rc[dx + 1] - rc[dx - 1]) -
                      (rc[dx + 2] - rc[dx - 2]);  // 24 x the mean gradient (five-point differences)
        const int e = lc[dx] - rc[dx];
        sum_eg += e * g;
        sum_gg += g * g;
      }
    } else {
      auto L = [&](int u) { return static_cast<int>(l[std::clamp(u, 0, w - 1)]); };
      auto R = [&](int u) { return static_cast<int>(rr[std::clamp(u, 0, w - 1)]); };
      for (int dx = -r; dx <= r; ++dx) {
        const int u = x + dx, ur = u - disparity;
        const int g = 8 * (L(u + 1) - L(u - 1)) - (L(u + 2) - L(u - 2)) + 8 * (R(ur + 1) - R(ur - 1)) -
                      (R(ur + 2) - R(ur - 2));
        const int e = L(u) - R(ur);
        sum_eg += e * g;
        sum_gg += g * g;
      }
    }
    num += sum_eg;
    den += sum_gg;
  }
  // With g = 24 gbar and e = L - R = -gbar delta:  sum e g = -24 gbar^2 delta, sum g g = 576 gbar^2.
  if (den == 0) return kNoRefinement;
  return static_cast<float>(-24.0 * static_cast<double>(num) / static_cast<double>(den));
}

void FinalizeRow(const sgm::WtaPixel* wta, const int16_t* right_best, int width, int y, const cv::Mat& grey_left,
                 const cv::Mat& grey_right, const StereoMatchOptions& o, float* disparity, float* confidence) {
  for (int x = 0; x < width; ++x) {
    const sgm::WtaPixel& p = wta[x];
    disparity[x] = kNaN;
    confidence[x] = 0.f;
    if (p.best < 0) continue;
    if (o.uniqueness > 0 && p.second != sgm::kInf && p.second * (1.0 - o.uniqueness) < p.cost) continue;
    if (o.lr_check >= 0) {
      const int xr = x - o.min_disparity - p.best;  // inside the image: best is a possible disparity
      const int rb = right_best[xr];
      if (rb < 0 || std::abs(rb - p.best) > o.lr_check) continue;
    }
    const int whole = o.min_disparity + p.best;
    float d = static_cast<float>(whole);
    if (o.subpixel && p.before != sgm::kInf && p.after != sgm::kInf) {
      const float delta = RefineSubpixel(grey_left, grey_right, x, y, whole);
      if (std::abs(delta) <= 1.f) {
        d += delta;
      } else {
        // No usable intensity gradient: parabola through the three costs.
        const int c0 = p.before, c1 = p.cost, c2 = p.after;
        const int rise = c0 + c2 - 2 * c1;
        if (rise > 0) d += 0.5f * static_cast<float>(c0 - c2) / static_cast<float>(rise);
      }
    }
    disparity[x] = d;
    confidence[x] = p.second == sgm::kInf ? 1.f
                                          : static_cast<float>(p.second - p.cost) / static_cast<float>(p.second);
  }
}

void FilterSpeckles(cv::Mat* disparity, int size, double range) {
  if (size <= 0) return;
  const int w = disparity->cols, h = disparity->rows;
  std::vector<int> label(static_cast<size_t>(w) * h, 0);
  std::vector<int> stack, region;
  float* d = disparity->ptr<float>(0);  // continuous: created by the matcher
  int next = 0;
  for (int start = 0; start < w * h; ++start) {
    if (label[start] || std::isnan(d[start])) continue;
    label[start] = ++next;
    region.clear();
    stack.assign(1, start);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      region.push_back(i);
      const int x = i % w, y = i / w;
      const int nb[4] = {x > 0 ? i - 1 : -1, x + 1 < w ? i + 1 : -1, y > 0 ? i - w : -1, y + 1 < h ? i + w : -1};
      for (int j : nb) {
        if (j < 0 || label[j] || std::isnan(d[j]) || std::abs(d[j] - d[i]) > range) continue;
        label[j] = next;
        stack.push_back(j);
      }
    }
    if (static_cast<int>(region.size()) < size)
      for (int i : region) d[i] = kNaN;
  }
}

void FillFromBackground(cv::Mat* disparity) {
  const int w = disparity->cols, h = disparity->rows;
  std::vector<char> row_has(h, 0);
  for (int y = 0; y < h; ++y) {
    float* d = disparity->ptr<float>(y);
    int x = 0;
    while (x < w) {
      if (!std::isnan(d[x])) {
        row_has[y] = 1;
        ++x;
        continue;
      }
      int end = x;
      while (end < w && std::isnan(d[end])) ++end;
      const float left = x > 0 ? d[x - 1] : kNaN, right = end < w ? d[end] : kNaN;
      const float v = std::isnan(left) ? right : std::isnan(right) ? left : std::min(left, right);
      if (!std::isnan(v)) std::fill(d + x, d + end, v);
      x = end;
    }
  }
  // Rows without any value: copy the nearest row that has one (the upper one on ties).
  int last = -1;
  std::vector<int> nearest(h, -1);
  for (int y = 0; y < h; ++y) {
    if (row_has[y]) last = y;
    nearest[y] = last;
  }
  last = -1;
  for (int y = h - 1; y >= 0; --y) {
    if (row_has[y]) last = y;
    if (row_has[y]) continue;
    const int up = nearest[y];
    const int src = up < 0 ? last : last < 0 ? up : (y - up <= last - y ? up : last);
    if (src >= 0) disparity->row(src).copyTo(disparity->row(y));
  }
}

StereoResult FinishResult(cv::Mat disparity, cv::Mat confidence, int outputs, const StereoMatchOptions& o) {
  FilterSpeckles(&disparity, o.speckle_size, o.speckle_range);
  StereoResult r;
  if (outputs & kStereoConfidence) {
    for (int y = 0; y < disparity.rows; ++y) {
      const float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      for (int x = 0; x < disparity.cols; ++x)
        if (std::isnan(d[x])) c[x] = 0.f;
    }
    r.confidence = confidence;
  }
  if (o.fill) FillFromBackground(&disparity);
  if (outputs & kStereoFixed16) {
    r.fixed16.create(disparity.size(), CV_16SC1);
    const int invalid = 16 * (o.min_disparity - 1);
    for (int y = 0; y < disparity.rows; ++y) {
      const float* d = disparity.ptr<float>(y);
      int16_t* f = r.fixed16.ptr<int16_t>(y);
      for (int x = 0; x < disparity.cols; ++x) {
        const long v = std::isnan(d[x]) ? invalid : std::lround(16.0 * d[x]);
        f[x] = static_cast<int16_t>(std::clamp<long>(v, -32768, 32767));
      }
    }
  }
  r.disparity = disparity;
  return r;
}

}  // namespace stereorig::stereo_detail
