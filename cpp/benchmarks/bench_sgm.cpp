// Stereo matching, stereorig vs OpenCV, same process, same pairs, same threads: one table of time per pair,
// million cost cells (pixels x disparities) per second, and ground-truth scores.
//   bench_sgm [--data DIR] [--opencv-data DIR] [--threads N] [--min-time SECONDS]
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "../tests/stereo/stereo_eval.h"
#include "bench_common.h"
#include "stereorig/stereo/sgm.h"

namespace {

using stereorig::bench::FromOpenCV;
using stereorig::bench::TimeMs;
using Matcher = stereorig::bench::PairFunction;

Matcher OpenCVSGBM(int mode, int nd) {
  const int bs = 3;
  auto m = cv::StereoSGBM::create(0, nd, bs, 8 * bs * bs, 32 * bs * bs, 1, 63, 10, 100, 2, mode);
  return [m](const cv::Mat& l, const cv::Mat& r) {
    cv::Mat f;
    m->compute(l, r, f);
    return FromOpenCV(f, 0);
  };
}

Matcher OpenCVBM(int nd) {
  auto m = cv::StereoBM::create(nd, 9);
  m->setUniquenessRatio(10);
  m->setSpeckleWindowSize(100);
  m->setSpeckleRange(2);
  m->setDisp12MaxDiff(1);
  return [m](const cv::Mat& l, const cv::Mat& r) {
    cv::Mat f;
    m->compute(l, r, f);
    return FromOpenCV(f, 0);
  };
}

struct Config {
  std::string name;
  std::function<Matcher(int nd, int threads)> make;
};

}  // namespace

int main(int argc, char** argv) {
  std::string data = STEREORIG_STEREO_DATA, opencv_data = STEREORIG_OPENCV_DATA;
  int threads = 2;
  double min_time = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_sgm: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--data")
      data = next();
    else if (a == "--opencv-data")
      opencv_data = next();
    else if (a == "--threads")
      threads = std::stoi(next());
    else if (a == "--min-time")
      min_time = std::stod(next());
    else {
      std::fprintf(stderr, "usage: bench_sgm [--data DIR] [--opencv-data DIR] [--threads N] [--min-time S]\n");
      return 2;
    }
  }
  cv::setNumThreads(threads);
  std::vector<stereorig::eval::Pair> pairs = {stereorig::eval::LoadMiddlebury2003(data, "teddy"),
                                              stereorig::eval::LoadMiddlebury2003(data, "cones"),
                                              stereorig::eval::LoadAloeHalf(opencv_data)};
  for (auto& p : pairs) {
    if (p.left.empty() || p.gt.empty()) {
      std::fprintf(stderr, "bench_sgm: cannot read pair %s (data %s, %s)\n", p.name.c_str(), data.c_str(),
                   opencv_data.c_str());
      return 1;
    }
    cv::cvtColor(p.left, p.left, cv::COLOR_BGR2GRAY);  // every matcher gets the same grey pair
    cv::cvtColor(p.right, p.right, cv::COLOR_BGR2GRAY);
  }
  const std::vector<std::string> simd = stereorig::StereoSimdTargets();
  auto sgm = [](int paths, int thr, bool fill, std::string target) {
    return [=](int nd, int t) -> Matcher {
      stereorig::StereoSGMOptions o;
      o.num_disparities = nd;
      o.paths = paths;
      o.num_threads = thr > 0 ? thr : t;
      o.fill = fill;
      o.simd = target;
      stereorig::StereoSGM m(o);
      return [m](const cv::Mat& l, const cv::Mat& r) { return m.Compute(l, r); };
    };
  };
  std::vector<Config> configs = {
      {"ours SGM 8-path", sgm(8, 0, true, "auto")},
      {"ours SGM 8-path fill=off", sgm(8, 0, false, "auto")},
      {"ours SGM 5-path", sgm(5, 0, true, "auto")},
      {"ours SGM 4-path", sgm(4, 0, true, "auto")},
      {"ours SGM 8-path 1 thread", sgm(8, 1, true, "auto")},
      {"ours SGM 8-path " + simd.back() + " (portable)", sgm(8, 0, true, simd.back())},
      {"ours block SAD 9x9",
       [](int nd, int t) -> Matcher {
         stereorig::StereoBlockOptions o;
         o.num_disparities = nd;
         o.num_threads = t;
         stereorig::StereoBlockMatcher m(o);
         return [m](const cv::Mat& l, const cv::Mat& r) { return m.Compute(l, r); };
       }},
      {"OpenCV SGBM (MODE_SGBM)", [](int nd, int) { return OpenCVSGBM(cv::StereoSGBM::MODE_SGBM, nd); }},
      {"OpenCV SGBM MODE_HH", [](int nd, int) { return OpenCVSGBM(cv::StereoSGBM::MODE_HH, nd); }},
      {"OpenCV SGBM MODE_SGBM_3WAY", [](int nd, int) { return OpenCVSGBM(cv::StereoSGBM::MODE_SGBM_3WAY, nd); }},
      {"OpenCV SGBM MODE_HH4", [](int nd, int) { return OpenCVSGBM(cv::StereoSGBM::MODE_HH4, nd); }},
      {"OpenCV StereoBM 9x9", [](int nd, int) { return OpenCVBM(nd); }},
  };
  std::printf("# stereo matching, %d threads (ours and OpenCV), SIMD %s; grey input; median of >= 5 runs\n", threads,
              simd.front().c_str());
  std::printf("# bad-t: share of GT pixels without a value or off by > t px; bad2/valid: among pixels with a value\n");
  std::printf("# x3WAY / xHH: OpenCV MODE_SGBM_3WAY / MODE_HH time divided by this row's time\n");
  std::printf("# cpu ms: process CPU time per pair, all threads (the machine may be shared: compare within a run)\n");
  std::printf("%-8s %-34s %9s %8s %9s %7s %7s %8s %8s %10s %7s %7s\n", "pair", "method", "ms/pair", "cpu ms",
              "Mcells/s", "bad-1", "bad-2", "density", "avg err", "bad2/valid", "x3WAY", "xHH");
  for (const auto& p : pairs) {
    std::map<std::string, double> ms, cpu;
    std::vector<std::pair<std::string, stereorig::eval::Scores>> scores;
    for (const auto& c : configs) {
      cv::Mat out;
      ms[c.name] = TimeMs(c.make(p.num_disparities, threads), p.left, p.right, min_time, &out, &cpu[c.name]);
      scores.emplace_back(c.name, stereorig::eval::Score(out, p.gt));
    }
    const double t3 = ms["OpenCV SGBM MODE_SGBM_3WAY"], thh = ms["OpenCV SGBM MODE_HH"];
    for (const auto& [name, s] : scores) {
      const double t = ms[name];
      const double mcells = double(p.left.total()) * p.num_disparities / (t * 1e3);
      std::printf("%-8s %-34s %9.2f %8.2f %9.0f %6.1f%% %6.1f%% %7.1f%% %8.2f %9.1f%% %7.2f %7.2f\n", p.name.c_str(),
                  name.c_str(), t, cpu[name], mcells, 100 * s.bad1, 100 * s.bad2, 100 * s.density, s.avg_error,
                  100 * s.bad2_valid, t3 / t, thh / t);
    }
    std::fflush(stdout);
  }
  return 0;
}
