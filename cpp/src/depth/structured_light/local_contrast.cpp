// Local contrast normalization in one pass over the image: exact integer box sums of I and I^2 (column sums
// slid down the rows, prefix sums along each row), then the per-pixel float step. It replaces a chain of
// OpenCV calls that made ten full-size float images per frame (a third of the decoder's page faults).
#include "depth/structured_light/local_contrast.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "stereorig/core/parallel.h"

namespace stereorig::speckle_detail {
namespace {

// BORDER_REFLECT index (fedcba|abcdef), for any offset (windows larger than the image reflect again).
int Reflect(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i - 1 : 2 * n - i - 1;
  return i;
}

// Window sums of I in int32 (65535 * 181^2 < 2^31) and of I^2 in SumSq: int32 for 8-bit input
// (255^2 * 181^2 < 2^31), int64 for 16-bit input. Signed, so they convert to float in one SSE2 instruction.
template <typename T, typename SumSq>
void NormalizeRows(const cv::Mat& image, int window, float eps, int y0, int y1, cv::Mat* out) {
  const int w = image.cols, h = image.rows, r = window / 2;
  const float inv_n = 1.0f / static_cast<float>(window * window);
  std::vector<int32_t> col(w, 0), pre(w + 2 * r + 1);
  std::vector<SumSq> col_sq(w, 0), pre_sq(w + 2 * r + 1);
  std::vector<int> xs(w + 2 * r);  // reflected column of each padded column
  for (int j = 0; j < w + 2 * r; ++j) xs[j] = Reflect(j - r, w);
  auto add_row = [&](int y, int sign) {
    const T* p = image.ptr<T>(Reflect(y, h));
    if (sign > 0) {
      for (int x = 0; x < w; ++x) {
        col[x] += p[x];
        col_sq[x] += static_cast<SumSq>(p[x]) * p[x];
      }
    } else {
      for (int x = 0; x < w; ++x) {
        col[x] -= p[x];
        col_sq[x] -= static_cast<SumSq>(p[x]) * p[x];
      }
    }
  };
  for (int y = y0 - r; y < y0 + r; ++y) add_row(y, 1);
  for (int y = y0; y < y1; ++y) {
    add_row(y + r, 1);
    // Window sums along the row from prefix sums over the reflected, padded row of column sums.
    pre[0] = 0;
    pre_sq[0] = 0;
    for (int j = 0; j < w + 2 * r; ++j) {
      pre[j + 1] = pre[j] + col[xs[j]];
      pre_sq[j + 1] = pre_sq[j] + col_sq[xs[j]];
    }
    // One loop the compiler vectorizes (with the flags in CMakeLists.txt).
    const T* p = image.ptr<T>(y);
    uint8_t* o = out->ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const float m = static_cast<float>(pre[x + window] - pre[x]) * inv_n;
      const float m2 = static_cast<float>(pre_sq[x + window] - pre_sq[x]) * inv_n;
      const float sd = std::sqrt(std::max(m2 - m * m, 0.0f)) + eps;
      const float v = std::min(std::max((static_cast<float>(p[x]) - m) * 40.0f / sd + 128.0f, 0.0f), 255.0f);
      // Round to nearest, ties to even (as cvRound): adding and removing 1.5 * 2^23 leaves no fraction bits.
      o[x] = static_cast<uint8_t>(static_cast<int32_t>((v + 12582912.0f) - 12582912.0f));
    }
    add_row(y - r, -1);
  }
}

}  // namespace

cv::Mat NormalizeContrast(const cv::Mat& image, int window, double eps, int num_threads) {
  CV_Assert(image.type() == CV_8UC1 || image.type() == CV_16UC1);
  CV_Assert(window >= 1 && window % 2 == 1 && window <= kMaxContrastWindow);
  cv::Mat out(image.size(), CV_8UC1);
  // 64-row bands: each restarts its column sums (window - 1 extra rows of additions, a few per cent).
  ParallelRows(
      image.rows, num_threads,
      [&](int y0, int y1) {
        if (image.depth() == CV_8U)
          NormalizeRows<uint8_t, int32_t>(image, window, static_cast<float>(eps), y0, y1, &out);
        else
          NormalizeRows<uint16_t, int64_t>(image, window, static_cast<float>(eps), y0, y1, &out);
      },
      64);
  return out;
}

}  // namespace stereorig::speckle_detail
