// Speckle decoding, stereorig (block matcher, SGM) vs OpenCV (StereoBM, StereoSGBM 3-way) on the same
// simulated IR / reference pairs (Kinect-like VGA, f = 580 px, b = 7.5 cm, z0 = 1 m), same threads:
// per scene RMS depth error against the ray caster's truth, the model sigma_Z = Z^2 sigma_d / (f b) with
// sigma_d measured on a calibration scene (tilted plane at 2.5 m, other seeds), density on reachable pixels,
// and decode time (median wall ms and its fps, and process CPU ms per decode over all threads). Two more rows
// decode only the Kinect's nominal range 0.8..4 m (fewer disparities).
//   bench_structured_light [--threads N] [--min-time SECONDS]
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "../tests/depth/speckle_scenes.h"
#include "bench_common.h"

namespace {

using namespace stereorig;
using namespace stereorig::speckle_test;
using bench::Clock;
using Decode = bench::PairFunction;  // depth, float metres, NaN = none

cv::Mat OpenCVDepth(const cv::Mat& fixed16, int min_disparity) {
  return SpeckleDepthFromDisparity(bench::FromOpenCV(fixed16, min_disparity), Geometry(), 0.5, 5.0);
}

struct Method {
  std::string name;
  Decode decode;
  double sigma_d = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  double min_time = 1.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--min-time") && i + 1 < argc)
      min_time = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--threads N] [--min-time SECONDS]\n", argv[0]);
      return 2;
    }
  }
  cv::setNumThreads(threads);
  SpecklePatternOptions pattern;
  pattern.seed = 7;
  const SpeckleProjector projector(KinectIr(), kBaseline, 0.4, pattern);
  const cv::Mat reference = SpeckleReference(projector, kZ0);
  int min_d, num_d;
  SpeckleDisparityRange(Geometry(), 0.5, 5.0, &min_d, &num_d);
  const int num16 = (num_d + 15) / 16 * 16;

  SpeckleDecodeOptions block_o, sgm_o;
  block_o.block.num_threads = threads;
  sgm_o.method = SpeckleMatcher::kSGM;
  sgm_o.sgm.num_threads = threads;
  const SpeckleDecoder block(Geometry(), block_o), sgm(Geometry(), sgm_o);
  // The Kinect's nominal range, 0.8..4 m: 47 instead of 82 disparities (depths beyond 4 m become holes).
  SpeckleDecodeOptions block_k = block_o, sgm_k = sgm_o;
  block_k.z_min = sgm_k.z_min = 0.8;
  block_k.z_max = sgm_k.z_max = 4.0;
  const SpeckleDecoder block_kinect(Geometry(), block_k), sgm_kinect(Geometry(), sgm_k);
  auto bm = cv::StereoBM::create(num16, 9);
  bm->setMinDisparity(min_d);
  bm->setUniquenessRatio(5);
  bm->setSpeckleWindowSize(60);
  bm->setSpeckleRange(16);
  bm->setDisp12MaxDiff(1);
  auto sgbm = cv::StereoSGBM::create(min_d, num16, 5, 8 * 25, 32 * 25, 1, 63, 5, 60, 1, cv::StereoSGBM::MODE_SGBM_3WAY);
  std::vector<Method> methods = {
      {"stereorig block 9x9", [&](const cv::Mat& i, const cv::Mat& r) { return block.Decode(i, r); }},
      {"stereorig SGM 4-path", [&](const cv::Mat& i, const cv::Mat& r) { return sgm.Decode(i, r); }},
      {"OpenCV StereoBM 9x9",
       [&](const cv::Mat& i, const cv::Mat& r) {
         cv::Mat d;
         bm->compute(i, r, d);
         return OpenCVDepth(d, min_d);
       }},
      {"OpenCV SGBM 3WAY 5x5",
       [&](const cv::Mat& i, const cv::Mat& r) {
         cv::Mat d;
         sgbm->compute(i, r, d);
         return OpenCVDepth(d, min_d);
       }},
      {"stereorig block 0.8-4m", [&](const cv::Mat& i, const cv::Mat& r) { return block_kinect.Decode(i, r); }},
      {"stereorig SGM 0.8-4m", [&](const cv::Mat& i, const cv::Mat& r) { return sgm_kinect.Decode(i, r); }},
  };
  // sigma_d of each method on the calibration scene.
  {
    SpecklePatternOptions p;
    p.seed = 101;
    const SpeckleProjector cal_proj(KinectIr(), kBaseline, 0.4, p);
    const cv::Mat cal_ref = SpeckleReference(cal_proj, kZ0);
    SpeckleRenderOptions o;
    o.noise_seed = 202;
    const SpeckleFrame f = SimulateSpeckle(TiltedPlane(2.5), cal_proj, Rigid3d(), o);
    for (Method& m : methods) m.sigma_d = Score(m.decode(f.ir, cal_ref), f, Geometry(), 1.0).disparity_rms;
  }
  std::printf("VGA 640x480, f = 580 px, b = 0.075 m, z0 = 1 m, depths 0.5..5 m (%d disparities from %d), %d threads\n",
              num_d, min_d, threads);
  std::printf("%-22s %-10s %10s %10s %7s %8s %8s %9s %7s %8s\n", "method", "scene", "rms [m]", "model [m]", "ratio",
              "sigma_d", "density", "ms", "fps", "cpu ms");
  struct SceneCase {
    std::string name;
    Scene scene;
    bool edges;
  };
  const std::vector<SceneCase> scenes = {{"plane 1 m", TiltedPlane(1.0), false},
                                         {"plane 2 m", TiltedPlane(2.0), false},
                                         {"plane 3 m", TiltedPlane(3.0), false},
                                         {"plane 4 m", TiltedPlane(4.0), false},
                                         {"boxes 3 m", BoxScene(3.0), true}};
  for (const SceneCase& sc : scenes) {
    SpeckleRenderOptions o;
    o.noise_seed = 1000 + (&sc - scenes.data());
    const auto t0 = Clock::now();
    const SpeckleFrame f = SimulateSpeckle(sc.scene, projector, Rigid3d(), o);
    const double sim_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const cv::Mat band = sc.edges ? EdgeBand(f) : cv::Mat();
    std::vector<double> ms_of, rms_of;
    for (const Method& m : methods) {
      cv::Mat depth;
      double cpu_ms;
      const double ms = bench::TimeMs(m.decode, f.ir, reference, min_time, &depth, &cpu_ms, 300);
      const DepthScore all = Score(depth, f, Geometry(), m.sigma_d);
      const DepthScore s = sc.edges ? Score(depth, f, Geometry(), m.sigma_d, band) : all;
      std::printf("%-22s %-10s %10.5f %10.5f %7.3f %8.4f %8.4f %9.2f %7.1f %8.2f\n", m.name.c_str(), sc.name.c_str(),
                  s.rms, s.model_sigma, s.rms / s.model_sigma, m.sigma_d, all.density, ms, 1000.0 / ms, cpu_ms);
      ms_of.push_back(cpu_ms);
      rms_of.push_back(s.rms);
    }
    std::printf(
        "%-22s %-10s ratios ours/OpenCV: block/StereoBM cpu time %.2f rms %.2f; SGM/SGBM cpu time %.2f rms %.2f\n", "",
        sc.name.c_str(), ms_of[0] / ms_of[2], rms_of[0] / rms_of[2], ms_of[1] / ms_of[3], rms_of[1] / rms_of[3]);
    std::printf("%-22s %-10s simulate %.1f ms\n", "", sc.name.c_str(), sim_ms);
  }
  std::printf(
      "(rms on the box scene excludes a 5-px band around depth and shadow edges; density counts all "
      "reachable pixels up to 5 m, so the 0.8-4m rows leave the plane's far half at 4 m as holes by design; "
      "ms and fps: median wall time per decode on the given threads; cpu ms: process CPU time per decode, all "
      "threads)\n");
  return 0;
}
