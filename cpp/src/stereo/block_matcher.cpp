// Block matcher: sum of absolute differences of 8-bit grey over a square window, then the SGM's own
// winner-take-all and post-processing. The per-row work is one SIMD kernel (block_kernels.cpp).
#include <algorithm>
#include <vector>

#include <opencv2/core.hpp>

#include "stereo/match_common.h"
#include "stereo/sgm/kernels.h"
#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"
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
          "window " + std::to_string(o.block_size) + " is larger than the image (" + std::to_string(left.cols) + "x" +
              std::to_string(left.rows) + ")");
  const sgm::Kernels& k = sgm::GetKernels(o.simd);
  const int threads = ThreadCount(o.num_threads);
  const int w = left.cols, h = left.rows, d = o.num_disparities, r = o.block_size / 2;
  const int dp = stereo_detail::RoundUp(d, k.lanes8);
  cv::Mat g8l, g8r;
  stereo_detail::GreyImages(left, right, &g8l, &g8r);
  cv::Mat pl, pr;
  cv::copyMakeBorder(g8l, pl, r, r, r, r, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(g8r, pr, r, r, r, r, cv::BORDER_REPLICATE);
  const int pw = w + 2 * r;

  // Reversed right rows for the kernel (rev[pw - 1 - v] = R(v) of padded column v), with zero guards wide
  // enough for every read: indices min_disparity .. pw - 2 + min_disparity + dp of each row.
  const int guard = dp + std::abs(o.min_disparity) + 1;
  cv::Mat reversed(pr.rows, pw + 2 * guard, CV_8UC1, cv::Scalar(0));
  cv::flip(pr, reversed.colRange(guard, guard + pw), 1);

  cv::Mat disparity(h, w, CV_32FC1), confidence;
  if (outputs & kStereoConfidence) confidence.create(h, w, CV_32FC1);
  // Rows per task: the column sums restart at each task (2r extra rows), so tasks are independent and the
  // result does not depend on the split; about four tasks per thread.
  const int chunk = std::clamp((h + 4 * threads - 1) / (4 * threads), 16, 64);
  ParallelFor((h + chunk - 1) / chunk, threads, [&](int task) {
    // Column sums: pixel-major with the disparities contiguous (dp of them, the kernels' layout).
    std::vector<uint16_t> colsum(static_cast<size_t>(pw) * dp, 0), acc(dp);
    std::vector<uint16_t> tscratch(3 * static_cast<size_t>(dp) + 32);
    std::vector<uint32_t> rscratch(static_cast<size_t>(w) + dp);
    std::vector<sgm::WtaPixel> wta(w);
    std::vector<int16_t> right_best(w);
    sgm::BlockRowArgs args{};
    args.colsum = colsum.data();
    args.width = w;
    args.radius = r;
    args.min_disp = o.min_disparity;
    args.d = d;
    args.dp = dp;
    args.acc = acc.data();
    args.tscratch = stereo_detail::Align64(tscratch.data());
    args.rscratch = rscratch.data();
    auto row = [&](int py, const uint8_t** l, const uint8_t** rr) {
      *l = pl.ptr<uint8_t>(py);
      *rr = reversed.ptr<uint8_t>(py) + guard;
    };
    const int y0 = task * chunk, y1 = std::min(h, y0 + chunk);
    for (int py = y0; py < y0 + 2 * r; ++py) {  // the window's first 2r rows: column sums only
      row(py, &args.add_left, &args.add_right);
      k.block_row(args);
    }
    args.out = wta.data();
    args.right_best = right_best.data();
    for (int y = y0; y < y1; ++y) {
      row(y + 2 * r, &args.add_left, &args.add_right);
      if (y > y0) row(y - 1, &args.sub_left, &args.sub_right);
      k.block_row(args);
      stereo_detail::FinalizeRow(wta.data(), right_best.data(), w, y, g8l, g8r, o, disparity.ptr<float>(y),
                                 confidence.empty() ? nullptr : confidence.ptr<float>(y));
    }
  });
  return stereo_detail::FinishResult(disparity, confidence, outputs, o);
}

}  // namespace stereorig
