// Robust fundamental matrix: stereorig's LO-RANSAC against cv::findFundamentalMat (FM_RANSAC, and USAC_ACCURATE)
// on synthetic two-view scenes with 0.5 px noise and a given outlier fraction, same threshold and confidence.
// Prints per configuration, averaged over the trials: time per call, recall of the true inliers, outliers
// accepted, the mean Sampson distance of the TRUE inliers under each F (the same points for every method),
// and the mean Sampson distance over each method's own inliers.
// Thresholds differ in meaning: ours bounds the Sampson distance d_S; FM_RANSAC bounds max(d1, d2), the larger
// point-to-epipolar-line distance of the two images, and d_S ~ d / sqrt(2) when d1 ~ d2. The row
// "thr*sqrt2" gives FM_RANSAC the threshold that roughly matches ours in meaning.
// "stereorig RANSAC+refit" turns off the LO step and the final Levenberg-Marquardt (linear refit only).
// Usage: bench_epipolar [--trials N] [--threshold PX]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <string>
#include <vector>

#include "stereorig/stereo/epipolar.h"
#include "two_view_scene.h"

namespace {

using stereorig::FundamentalRansacOptions;
using stereorig::Points2d;
using stereorig::test::TwoViewScene;

struct Tally {
  double ms = 0, recall = 0, false_rate = 0, sampson_true = 0, sampson_own = 0;
  int runs = 0;
};

using Estimator = std::function<Eigen::Matrix3d(const TwoViewScene&, std::vector<std::uint8_t>*)>;

void Measure(const TwoViewScene& s, const Estimator& estimate, Tally* t) {
  std::vector<std::uint8_t> mask;
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Matrix3d F = estimate(s, &mask);
  t->ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  int inl = 0, rec = 0, out = 0, fal = 0, own = 0;
  double sum_true = 0, sum_own = 0;
  for (std::size_t i = 0; i < s.left.size(); ++i) {
    const double d = std::sqrt(stereorig::SampsonError(F, s.left[i], s.right[i]));
    if (s.is_inlier[i]) {
      ++inl;
      rec += mask[i] != 0;
      sum_true += d;
    } else {
      ++out;
      fal += mask[i] != 0;
    }
    if (mask[i]) ++own, sum_own += d;
  }
  t->recall += static_cast<double>(rec) / inl;
  t->false_rate += out ? static_cast<double>(fal) / out : 0.0;
  t->sampson_true += sum_true / inl;
  t->sampson_own += own ? sum_own / own : 0.0;
  ++t->runs;
}

Estimator OpenCV(int method, double threshold) {
  return [method, threshold](const TwoViewScene& s, std::vector<std::uint8_t>* mask) {
    std::vector<uchar> m;
    const cv::Mat F = cv::findFundamentalMat(stereorig::test::ToCv(s.left), stereorig::test::ToCv(s.right), method,
                                             threshold, 0.99, 10000, m);
    mask->assign(m.begin(), m.end());
    if (F.rows != 3) return Eigen::Matrix3d(Eigen::Matrix3d::Zero());
    return Eigen::Matrix3d(stereorig::test::FromCv(F));
  };
}

Estimator Ours(double threshold, bool lo_and_refine, unsigned seed) {
  return [=](const TwoViewScene& s, std::vector<std::uint8_t>* mask) {
    FundamentalRansacOptions o;
    o.threshold_px = threshold;
    o.confidence = 0.99;
    o.seed = seed;
    o.local_optimization = o.refine = lo_and_refine;
    const auto r = stereorig::FindFundamentalRansac(s.left, s.right, o);
    *mask = r.inliers;
    return r.F;
  };
}

}  // namespace

int main(int argc, char** argv) try {
  int trials = 10;
  double threshold = 1.5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--trials") && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--threshold") && i + 1 < argc) {
      threshold = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_epipolar [--trials N] [--threshold PX]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);
  std::printf("Robust F, noise 0.5 px, threshold %.2f px, confidence 0.99, %d trials per row\n", threshold, trials);
  std::printf("%6s %5s  %-26s %9s %8s %8s %12s %12s\n", "N", "out", "method", "ms/call", "recall", "false+",
              "sampson_true", "sampson_own");
  for (int n : {200, 1000, 4000}) {
    for (double outliers : {0.3, 0.5}) {
      const char* names[] = {"stereorig LO-RANSAC+LM", "stereorig RANSAC+refit", "cv FM_RANSAC",
                             "cv FM_RANSAC thr*sqrt2", "cv USAC_ACCURATE"};
      Tally tally[5];
      for (int k = 0; k < trials; ++k) {
        const TwoViewScene s = stereorig::test::MakeScene(1000 + 31 * k + n, n, 0.5, outliers);
        Measure(s, Ours(threshold, true, k), &tally[0]);
        Measure(s, Ours(threshold, false, k), &tally[1]);
        Measure(s, OpenCV(cv::FM_RANSAC, threshold), &tally[2]);
        Measure(s, OpenCV(cv::FM_RANSAC, threshold * std::sqrt(2.0)), &tally[3]);
        Measure(s, OpenCV(cv::USAC_ACCURATE, threshold), &tally[4]);
      }
      for (int m = 0; m < 5; ++m) {
        const Tally& t = tally[m];
        std::printf("%6d %5.2f  %-26s %9.2f %8.4f %8.4f %12.4f %12.4f\n", n, outliers, names[m], t.ms / t.runs,
                    t.recall / t.runs, t.false_rate / t.runs, t.sampson_true / t.runs, t.sampson_own / t.runs);
      }
    }
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_epipolar: %s\n", e.what());
  return 1;
}
