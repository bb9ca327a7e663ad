#include "stereo/match_common.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"
#include "stereorig/image/color.h"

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

// Matching costs are computed on one 16-bit intensity channel; colour inputs become gray with the library's one
// RGB-to-gray arithmetic (stereorig/image/color.h, OpenCV's BT.601 weights).
cv::Mat ToGrey16(const cv::Mat& image) {
  const cv::Mat gray = RgbToGray(image);
  cv::Mat out;
  gray.convertTo(out, CV_16U);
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

namespace {

// The two sums of the Gauss-Newton step (see RefineSubpixel). They fit 32 bits: |e| <= 255, |g| <= 4590, 15 terms.
struct SubpixelSums {
  int num, den;
};

float SubpixelStep(int num, int den) {
  if (den == 0) return kNoRefinement;
  return static_cast<float>(-24.0 * static_cast<double>(num) / static_cast<double>(den));
}

SubpixelSums ClampedSums(const cv::Mat& grey_left, const cv::Mat& grey_right, int x, int y, int disparity) {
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
        const int g =
            8 * (L(u + 1) - L(u - 1)) - (L(u + 2) - L(u - 2)) + 8 * (R(ur + 1) - R(ur - 1)) - (R(ur + 2) - R(ur - 2));
        const int e = L(u) - R(ur);
        sum_eg += e * g;
        sum_gg += g * g;
      }
    }
    num += sum_eg;
    den += sum_gg;
  }
  return SubpixelSums{static_cast<int>(num), static_cast<int>(den)};
}

}  // namespace

float RefineSubpixel(const cv::Mat& grey_left, const cv::Mat& grey_right, int x, int y, int disparity) {
  // With g = 24 gbar and e = L - R = -gbar delta:  sum e g = -24 gbar^2 delta, sum g g = 576 gbar^2.
  const SubpixelSums s = ClampedSums(grey_left, grey_right, x, y, disparity);
  return SubpixelStep(s.num, s.den);
}

namespace {

// One row of the sub-pixel window, padded for 8-lane loads: grey values and 24 x the mean five-point gradient
// at every x, neighbours clamped to the row (equal to RefineSubpixel's unclamped differences wherever
// x - 2 >= 0 and x + 2 < width, which is all InsideSums reads).
void WindowRow(const uint8_t* p, int w, int16_t* grey, int16_t* grad) {
  auto at = [&](int u) { return static_cast<int>(p[std::clamp(u, 0, w - 1)]); };
  for (int x = 0; x < w; ++x) grey[x] = p[x];
  for (int x = 0; x < std::min(w, 2); ++x)
    grad[x] = static_cast<int16_t>(8 * (at(x + 1) - at(x - 1)) - (at(x + 2) - at(x - 2)));
  for (int x = 2; x < w - 2; ++x) grad[x] = static_cast<int16_t>(8 * (p[x + 1] - p[x - 1]) - (p[x + 2] - p[x - 2]));
  for (int x = std::max(2, w - 2); x < w; ++x)
    grad[x] = static_cast<int16_t>(8 * (at(x + 1) - at(x - 1)) - (at(x + 2) - at(x - 2)));
  for (int x = w; x < w + 8; ++x) grey[x] = grad[x] = 0;
}

constexpr int kWindowRows = 2 * kSubpixelRows + 1;

// The sub-pixel step of RefineSubpixel for a pixel whose window lies inside both images, from the padded rows
// of WindowRow: the same integer sums (no overflow in 32 bits: |e| <= 255, |g| <= 4590, 15 terms), so the
// same result.
SubpixelSums InsideSums(const int16_t* const* l, const int16_t* const* r, const int16_t* const* gl,
                        const int16_t* const* gr, int x, int disparity) {
  static_assert(kSubpixelRadius == 2, "the SSE2 path loads 8 lanes for the 5 columns");
  const int x0 = x - kSubpixelRadius, xr0 = x - disparity - kSubpixelRadius;
  int num, den;
#if defined(__SSE2__)
  const __m128i five = _mm_setr_epi16(-1, -1, -1, -1, -1, 0, 0, 0);
  __m128i eg = _mm_setzero_si128(), gg = _mm_setzero_si128();
  for (int k = 0; k < kWindowRows; ++k) {
    auto load = [](const int16_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
    const __m128i g = _mm_and_si128(_mm_add_epi16(load(gl[k] + x0), load(gr[k] + xr0)), five);
    const __m128i e = _mm_sub_epi16(load(l[k] + x0), load(r[k] + xr0));
    eg = _mm_add_epi32(eg, _mm_madd_epi16(e, g));
    gg = _mm_add_epi32(gg, _mm_madd_epi16(g, g));
  }
  auto total = [](__m128i v) {
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_cvtsi128_si32(v);
  };
  num = total(eg);
  den = total(gg);
#else
  num = den = 0;
  for (int k = 0; k < kWindowRows; ++k)
    for (int i = 0; i < 2 * kSubpixelRadius + 1; ++i) {
      const int g = gl[k][x0 + i] + gr[k][xr0 + i];
      num += (l[k][x0 + i] - r[k][xr0 + i]) * g;
      den += g * g;
    }
#endif
  return SubpixelSums{num, den};
}

}  // namespace

void FinalizeRow(const sgm::WtaPixel* wta, const int16_t* right_best, int width, int y, const cv::Mat& grey_left,
                 const cv::Mat& grey_right, const StereoMatchOptions& o, float* disparity, float* confidence) {
  // Gradient rows of the sub-pixel window (rows y - 1 .. y + 1, clamped), made on first use in this row.
  constexpr int kRows = kWindowRows;
  const int16_t* lrow[kRows];
  const int16_t* rrow[kRows];
  const int16_t* glrow[kRows];
  const int16_t* grrow[kRows];
  thread_local std::vector<int16_t> window;
  // Pixels waiting for their sub-pixel step: the divisions run in a loop of their own afterwards, where they
  // overlap instead of stalling the branchy checks (a third of this function's time before).
  thread_local std::vector<int> pending, num, den;
  thread_local std::vector<float> step;
  if (pending.size() < static_cast<size_t>(width)) {
    pending.resize(width);
    num.resize(width);
    den.resize(width);
    step.resize(width);
  }
  // Options and buffers in locals: the int stores below could otherwise alias them, forcing reloads.
  int* const pend = pending.data();
  int* const nums = num.data();
  int* const dens = den.data();
  const int min_d = o.min_disparity;
  const bool unique_check = o.uniqueness > 0, lr = o.lr_check >= 0, subpixel = o.subpixel;
  const double keep_share = 1.0 - o.uniqueness, lr_max = o.lr_check;
  int n = 0;
  bool have_grad = false;
  const int h = grey_left.rows, r = kSubpixelRadius;
  for (int x = 0; x < width; ++x) {
    const sgm::WtaPixel& p = wta[x];
    disparity[x] = kNaN;
    if (confidence) confidence[x] = 0.f;
    if (p.best < 0) continue;
    if (unique_check && p.second != sgm::kInf && p.second * keep_share < p.cost) continue;
    if (lr) {
      const int xr = x - min_d - p.best;  // inside the image: best is a possible disparity
      const int rb = right_best[xr];
      if (rb < 0 || std::abs(rb - p.best) > lr_max) continue;
    }
    const int whole = min_d + p.best;
    disparity[x] = static_cast<float>(whole);
    if (confidence)
      confidence[x] =
          p.second == sgm::kInf ? 1.f : static_cast<float>(p.second - p.cost) / static_cast<float>(p.second);
    if (!subpixel || p.before == sgm::kInf || p.after == sgm::kInf) continue;
    SubpixelSums sums;
    if (x - r - 2 >= 0 && x + r + 2 < width && x - whole - r - 2 >= 0 && x - whole + r + 2 < width) {
      if (!have_grad) {
        const size_t stride = static_cast<size_t>(width) + 8;
        window.resize(4 * kRows * stride);
        for (int k = 0; k < kRows; ++k) {
          const int v = std::clamp(y + k - kSubpixelRows, 0, h - 1);
          int16_t* row = window.data() + 4 * k * stride;
          WindowRow(grey_left.ptr<uint8_t>(v), width, row, row + stride);
          WindowRow(grey_right.ptr<uint8_t>(v), width, row + 2 * stride, row + 3 * stride);
          lrow[k] = row;
          glrow[k] = row + stride;
          rrow[k] = row + 2 * stride;
          grrow[k] = row + 3 * stride;
        }
        have_grad = true;
      }
      sums = InsideSums(lrow, rrow, glrow, grrow, x, whole);
    } else {
      sums = ClampedSums(grey_left, grey_right, x, y, whole);
    }
    pend[n] = x;
    nums[n] = sums.num;
    dens[n] = sums.den;
    ++n;
  }
  float* const steps = step.data();
  for (int k = 0; k < n; ++k) steps[k] = SubpixelStep(nums[k], dens[k]);
  for (int k = 0; k < n; ++k) {
    const int x = pend[k];
    const float delta = steps[k];
    if (std::abs(delta) <= 1.f) {
      disparity[x] += delta;
    } else {
      // No usable intensity gradient: parabola through the three costs.
      const sgm::WtaPixel& p = wta[x];
      const int c0 = p.before, c1 = p.cost, c2 = p.after;
      const int rise = c0 + c2 - 2 * c1;
      if (rise > 0) disparity[x] += 0.5f * static_cast<float>(c0 - c2) / static_cast<float>(rise);
    }
  }
}

namespace {

int FindRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

}  // namespace

void FilterSpeckles(cv::Mat* disparity, int size, double range, int threads) {
  if (size <= 0) return;
  // Connected components by runs: each row splits into runs of valid pixels whose horizontal neighbours are
  // within `range`; runs join (union-find, parents always older ids) where vertical neighbours are. Bands of
  // rows are labelled in parallel and then joined across their boundaries: the same regions as a flood fill.
  const int w = disparity->cols, h = disparity->rows;
  float* d = disparity->ptr<float>(0);                              // continuous: created by the matcher
  std::unique_ptr<int[]> run(new int[static_cast<size_t>(w) * h]);  // run id per pixel, -1 where NaN
  auto joined = [&](size_t i, size_t j) { return !(std::abs(d[j] - d[i]) > range); };
  const int bands = std::max(1, std::min(threads, h / 32));
  auto band_rows = [&](int b, int* y0, int* y1) {
    *y0 = static_cast<int>(static_cast<long>(h) * b / bands);
    *y1 = static_cast<int>(static_cast<long>(h) * (b + 1) / bands);
  };
  std::vector<std::vector<int>> band_parent(bands);
  ParallelFor(bands, threads, [&](int b) {
    int y0, y1;
    band_rows(b, &y0, &y1);
    std::vector<int>& parent = band_parent[b];
    parent.reserve(static_cast<size_t>(y1 - y0) * 16);
    for (int y = y0; y < y1; ++y) {
      const size_t row = static_cast<size_t>(y) * w;
      int cur = -1;
      int joined_up = -1;  // the run above last joined to cur: joining it again would change nothing
      for (int x = 0; x < w; ++x) {
        const size_t i = row + x;
        if (std::isnan(d[i])) {
          run[i] = cur = -1;
          continue;
        }
        if (cur < 0 || !joined(i - 1, i)) {
          cur = static_cast<int>(parent.size());
          parent.push_back(cur);
          joined_up = -1;
        }
        run[i] = cur;
        if (y == y0) continue;
        const int up = run[i - w];
        if (up >= 0 && up != joined_up && joined(i - w, i)) {
          const int ra = FindRoot(parent, up), rb = FindRoot(parent, cur);
          if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
          joined_up = up;
        }
      }
    }
  });
  // One id space: band b's ids follow band b - 1's.
  std::vector<int> base(bands + 1, 0);
  for (int b = 0; b < bands; ++b) base[b + 1] = base[b] + static_cast<int>(band_parent[b].size());
  std::vector<int> parent(base[bands]);
  for (int b = 0; b < bands; ++b)
    for (size_t r = 0; r < band_parent[b].size(); ++r) parent[base[b] + r] = band_parent[b][r] + base[b];
  for (int b = 1; b < bands; ++b) {
    int y0, y1;
    band_rows(b, &y0, &y1);
    const size_t row = static_cast<size_t>(y0) * w;
    for (int x = 0; x < w; ++x) {
      const size_t i = row + x;
      if (run[i] < 0 || run[i - w] < 0 || !joined(i - w, i)) continue;
      const int ra = FindRoot(parent, run[i - w] + base[b - 1]), rb = FindRoot(parent, run[i] + base[b]);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
  }
  // Region sizes at the final roots (parents point at older ids, so one ascending sweep flattens them).
  for (size_t r = 0; r < parent.size(); ++r) parent[r] = parent[parent[r]];
  std::vector<int> total(parent.size(), 0);
  for (int b = 0; b < bands; ++b) {
    int y0, y1;
    band_rows(b, &y0, &y1);
    for (size_t i = static_cast<size_t>(y0) * w; i < static_cast<size_t>(y1) * w; ++i)
      if (run[i] >= 0) ++total[parent[run[i] + base[b]]];
  }
  ParallelFor(bands, threads, [&](int b) {
    int y0, y1;
    band_rows(b, &y0, &y1);
    for (size_t i = static_cast<size_t>(y0) * w; i < static_cast<size_t>(y1) * w; ++i)
      if (run[i] >= 0 && total[parent[run[i] + base[b]]] < size) d[i] = kNaN;
  });
}

void FillFromBackground(cv::Mat* disparity, int threads) {
  const int w = disparity->cols, h = disparity->rows;
  std::vector<char> row_has(h, 0);
  auto fill_row = [&](int y) {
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
  };
  const int chunks = std::max(1, std::min(threads, h / 32));
  ParallelFor(chunks, threads, [&](int c) {
    const int y1 = static_cast<int>(static_cast<long>(h) * (c + 1) / chunks);
    for (int y = static_cast<int>(static_cast<long>(h) * c / chunks); y < y1; ++y) fill_row(y);
  });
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

void GreyImages(const cv::Mat& left, const cv::Mat& right, cv::Mat* grey8_left, cv::Mat* grey8_right,
                cv::Mat* grey16_left, cv::Mat* grey16_right) {
  if (left.type() == CV_8UC1 && right.type() == CV_8UC1) {
    *grey8_left = left;
    *grey8_right = right;
    return;
  }
  const cv::Mat g16l = ToGrey16(left), g16r = ToGrey16(right);
  const int shift = Grey8Shift(g16l, g16r, left.depth());
  *grey8_left = ToGrey8(g16l, shift);
  *grey8_right = ToGrey8(g16r, shift);
  if (grey16_left && left.depth() == CV_16U) *grey16_left = g16l;
  if (grey16_right && right.depth() == CV_16U) *grey16_right = g16r;
}

StereoResult FinishResult(cv::Mat disparity, cv::Mat confidence, int outputs, const StereoMatchOptions& o) {
  const int threads = ThreadCount(o.num_threads);
  FilterSpeckles(&disparity, o.speckle_size, o.speckle_range, threads);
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
  if (o.fill) FillFromBackground(&disparity, threads);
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
