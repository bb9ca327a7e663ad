// Block matcher: sum of absolute differences of 8-bit grey over a square window, then the SGM's own
// winner-take-all and post-processing. Plain loops (the compiler vectorises the inner ones).
#include <algorithm>
#include <vector>

#include "stereo/match_common.h"
#include "stereo/sgm/kernels.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/sgm.h"

namespace stereorig {

StereoBlockMatcher::StereoBlockMatcher(const StereoBlockOptions& options) : options_(options) {
  stereo_detail::CheckMatchOptions(options_);
  Require(options_.block_size >= 3 && options_.block_size <= 15 && options_.block_size % 2 == 1, "block_size",
          "expected an odd number in 3..15, got " + std::to_string(options_.block_size));
}

cv::Mat StereoBlockMatcher::Compute(const cv::Mat& left, const cv::Mat& right) const {
  return Compute(left, right, 0).disparity;
}

StereoResult StereoBlockMatcher::Compute(const cv::Mat& left, const cv::Mat& right, int outputs) const {
  const StereoBlockOptions& o = options_;
  stereo_detail::CheckPair(left, right, o);
  Require(o.block_size <= left.cols && o.block_size <= left.rows, "block_size",
          "window " + std::to_string(o.block_size) + " is larger than the image (" + std::to_string(left.cols) +
              "x" + std::to_string(left.rows) + ")");
  const sgm::Kernels& k = sgm::GetKernels(o.simd);
  const int threads = stereo_detail::ThreadCount(o.num_threads);
  const int w = left.cols, h = left.rows, d = o.num_disparities, r = o.block_size / 2;
  const int dp = stereo_detail::RoundUp(d, k.lanes8);
  const cv::Mat g16l = stereo_detail::ToGrey16(left), g16r = stereo_detail::ToGrey16(right);
  const int shift = stereo_detail::Grey8Shift(g16l, g16r, left.depth());
  const cv::Mat g8l = stereo_detail::ToGrey8(g16l, shift), g8r = stereo_detail::ToGrey8(g16r, shift);
  cv::Mat pl, pr;
  cv::copyMakeBorder(g8l, pl, r, r, r, r, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(g8r, pr, r, r, r, r, cv::BORDER_REPLICATE);
  const int pw = w + 2 * r;

  cv::Mat disparity(h, w, CV_32FC1), confidence(h, w, CV_32FC1);
  // Rows per task: the column sums restart at each task (2r extra rows), so tasks are independent and the
  // result does not depend on the split; about four tasks per thread.
  const int chunk = std::clamp((h + 4 * threads - 1) / (4 * threads), 16, 64);
  stereo_detail::ParallelFor((h + chunk - 1) / chunk, threads, [&](int task) {
    // Column sums and costs are pixel-major with the disparities contiguous (dp of them, the kernels'
    // layout), so every inner loop runs over disparities and the compiler vectorises it.
    std::vector<uint16_t> colsum(static_cast<size_t>(pw) * dp), cost(static_cast<size_t>(w) * dp, 0),
        total(3 * static_cast<size_t>(dp) + 32), acc(dp);
    std::vector<uint8_t> right_reversed(pw);
    std::vector<uint32_t> rscratch(static_cast<size_t>(w) + dp);
    std::vector<sgm::WtaPixel> wta(w);
    std::vector<int16_t> right_best(w);
    // Adds sign * |L(u) - R(u - s)| of padded row py to the column sums, s = min_disparity + i, for the i
    // where u - s lies inside the padded row (nothing elsewhere).
    auto add_row = [&](int py, int sign) {
      const uint8_t* a = pl.ptr<uint8_t>(py);
      const uint8_t* b = pr.ptr<uint8_t>(py);
      uint8_t* rev = right_reversed.data();  // rev[j] = b[pw - 1 - j]: R(u - s) = rev[pw - 1 - u + s]
      for (int j = 0; j < pw; ++j) rev[j] = b[pw - 1 - j];
      for (int u = 0; u < pw; ++u) {
        const int i0 = std::max(0, u - pw + 1 - o.min_disparity), i1 = std::min(d, u - o.min_disparity + 1);
        if (i0 >= i1) continue;
        uint16_t* __restrict cs = colsum.data() + static_cast<size_t>(u) * dp;
        const uint8_t* __restrict rr = rev + (pw - 1 - u + o.min_disparity);  // rr[i] = R(u - s_i)
        const int au = a[u];
        if (sign > 0) {
          for (int i = i0; i < i1; ++i) cs[i] = static_cast<uint16_t>(cs[i] + std::abs(au - rr[i]));
        } else {
          for (int i = i0; i < i1; ++i) cs[i] = static_cast<uint16_t>(cs[i] - std::abs(au - rr[i]));
        }
      }
    };
    const int y0 = task * chunk, y1 = std::min(h, y0 + chunk);
    for (int y = y0; y < y1; ++y) {
      if (y == y0) {
        std::fill(colsum.begin(), colsum.end(), 0);
        for (int py = y; py <= y + 2 * r; ++py) add_row(py, 1);
      } else {
        add_row(y - 1, -1);
        add_row(y + 2 * r, 1);
      }
      // Window sums along the row: cost(x) = colsum(x) + ... + colsum(x + 2r), slid one column at a time.
      uint16_t* __restrict sum = acc.data();
      std::fill(acc.begin(), acc.end(), 0);
      for (int u = 0; u < 2 * r; ++u) {
        const uint16_t* __restrict cs = colsum.data() + static_cast<size_t>(u) * dp;
        for (int i = 0; i < d; ++i) sum[i] = static_cast<uint16_t>(sum[i] + cs[i]);
      }
      for (int x = 0; x < w; ++x) {
        const uint16_t* __restrict in = colsum.data() + static_cast<size_t>(x + 2 * r) * dp;
        const uint16_t* __restrict out = colsum.data() + static_cast<size_t>(x) * dp;
        uint16_t* __restrict c = cost.data() + static_cast<size_t>(x) * dp;
        for (int i = 0; i < d; ++i) {
          const uint16_t v = static_cast<uint16_t>(sum[i] + in[i]);
          c[i] = v;
          sum[i] = static_cast<uint16_t>(v - out[i]);
        }
      }
      k.wta_row(cost.data(), nullptr, w, o.min_disparity, d, dp, stereo_detail::Align64(total.data()), rscratch.data(),
                wta.data(), right_best.data());
      stereo_detail::FinalizeRow(wta.data(), right_best.data(), w, y, g8l, g8r, o, disparity.ptr<float>(y),
                                 confidence.ptr<float>(y));
    }
  });
  return stereo_detail::FinishResult(disparity, confidence, outputs, o);
}

}  // namespace stereorig
