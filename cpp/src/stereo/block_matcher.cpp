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
  const int chunk = 16;  // rows per task; column sums restart at each chunk, so tasks are independent
  stereo_detail::ParallelFor((h + chunk - 1) / chunk, threads, [&](int task) {
    std::vector<uint16_t> colsum(static_cast<size_t>(d) * pw), cost(static_cast<size_t>(w) * dp, 0),
        total(3 * static_cast<size_t>(dp) + 32);
    std::vector<uint32_t> rscratch(static_cast<size_t>(w) + dp);
    std::vector<sgm::WtaPixel> wta(w);
    std::vector<int16_t> right_best(w);
    // |L(u) - R(u - s)| of padded row pr_y for every left padded column u (0 where u - s is outside).
    auto add_row = [&](int py, int sign) {
      const uint8_t* a = pl.ptr<uint8_t>(py);
      const uint8_t* b = pr.ptr<uint8_t>(py);
      for (int i = 0; i < d; ++i) {
        const int s = o.min_disparity + i;
        uint16_t* cs = colsum.data() + static_cast<size_t>(i) * pw;
        const int u0 = std::clamp(s, 0, pw), u1 = std::clamp(pw + s, 0, pw);
        for (int u = u0; u < u1; ++u) {
          const int diff = std::abs(a[u] - b[u - s]);
          cs[u] = static_cast<uint16_t>(cs[u] + sign * diff);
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
      for (int i = 0; i < d; ++i) {
        const uint16_t* cs = colsum.data() + static_cast<size_t>(i) * pw;
        unsigned acc = 0;
        for (int u = 0; u < 2 * r; ++u) acc += cs[u];
        for (int x = 0; x < w; ++x) {
          acc += cs[x + 2 * r];
          cost[static_cast<size_t>(x) * dp + i] = static_cast<uint16_t>(acc);
          acc -= cs[x];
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
