#pragma once
// Shared by the matcher benchmarks (bench_sgm, bench_structured_light): timing of repeated runs and OpenCV's
// fixed-point disparity turned into ours.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

namespace stereorig::bench {

using Clock = std::chrono::steady_clock;
// A matcher or decoder: (left or IR image, right or reference image) -> its float output.
using PairFunction = std::function<cv::Mat(const cv::Mat&, const cv::Mat&)>;

inline double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Median wall time of repeated runs (at least 5, until min_time has passed, at most max_runs), in ms, the mean
// CPU time of the process per run (all threads; less sensitive than wall time to other load on the machine),
// and the last output. One warm-up run first (allocations, dispatch).
inline double TimeMs(const PairFunction& f, const cv::Mat& a, const cv::Mat& b, double min_time, cv::Mat* out,
                     double* cpu_ms, std::size_t max_runs = 200) {
  *out = f(a, b);
  std::vector<double> ms;
  const auto start = Clock::now();
  const double cpu0 = ProcessCpuMs();
  while (ms.size() < 5 || std::chrono::duration<double>(Clock::now() - start).count() < min_time) {
    const auto t0 = Clock::now();
    *out = f(a, b);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (ms.size() >= max_runs) break;
  }
  *cpu_ms = (ProcessCpuMs() - cpu0) / ms.size();
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

// OpenCV's CV_16S disparity x16 as float pixels, NaN where OpenCV marks no match (below 16 * min_disparity).
inline cv::Mat FromOpenCV(const cv::Mat& fixed16, int min_disparity) {
  cv::Mat d(fixed16.size(), CV_32F);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const int v = fixed16.at<std::int16_t>(y, x);
      d.at<float>(y, x) = v < 16 * min_disparity ? NAN : v / 16.f;
    }
  return d;
}

}  // namespace stereorig::bench
