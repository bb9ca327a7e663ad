// OpenCV's cv::stereoCalibrate on given IR + colour corner pairs, for benchmarks/_depth_calibration_table.py (which
// compares it with stereorig's calibrate_depth_camera on the same detections against the simulation's truth).
//   bench_depth_calibration PAIRS.txt
// PAIRS.txt (plain text, whitespace separated): for the IR and then the colour camera "width height fx fy cx cy
// k1 k2 p1 p2 k3" (the start / held intrinsics); then the pair count; per pair its corner count n and n lines
// "X Y Z u_ir v_ir u_color v_color". Prints "key value" lines: fixed.* (CALIB_FIX_INTRINSIC) and joint.*
// (CALIB_USE_INTRINSIC_GUESS): rms, rvec (3 values), t (3 values), ms.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace {

struct Camera {
  cv::Size size;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(1, 5, CV_64F);
};

bool ReadCamera(std::ifstream& in, Camera* c) {
  double fx, fy, cx, cy;
  if (!(in >> c->size.width >> c->size.height >> fx >> fy >> cx >> cy)) return false;
  c->K.at<double>(0, 0) = fx;
  c->K.at<double>(1, 1) = fy;
  c->K.at<double>(0, 2) = cx;
  c->K.at<double>(1, 2) = cy;
  for (int k = 0; k < 5; ++k)
    if (!(in >> c->D.at<double>(k))) return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s PAIRS.txt\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  Camera ir, color;
  int pairs = 0;
  if (!ReadCamera(in, &ir) || !ReadCamera(in, &color) || !(in >> pairs) || pairs < 1) {
    std::fprintf(stderr, "%s: bad header\n", argv[1]);
    return 1;
  }
  std::vector<std::vector<cv::Point3f>> object(static_cast<std::size_t>(pairs));
  std::vector<std::vector<cv::Point2f>> a(object.size()), b(object.size());
  for (std::size_t i = 0; i < object.size(); ++i) {
    int n = 0;
    if (!(in >> n) || n < 4) {
      std::fprintf(stderr, "%s: pair %zu: bad corner count\n", argv[1], i);
      return 1;
    }
    for (int k = 0; k < n; ++k) {
      double X, Y, Z, u, v, s, t;
      if (!(in >> X >> Y >> Z >> u >> v >> s >> t)) {
        std::fprintf(stderr, "%s: pair %zu: truncated\n", argv[1], i);
        return 1;
      }
      object[i].emplace_back(static_cast<float>(X), static_cast<float>(Y), static_cast<float>(Z));
      a[i].emplace_back(static_cast<float>(u), static_cast<float>(v));
      b[i].emplace_back(static_cast<float>(s), static_cast<float>(t));
    }
  }
  const cv::TermCriteria tight(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 300, 1e-16);
  const struct {
    const char* name;
    int flags;
  } runs[] = {{"fixed", cv::CALIB_FIX_INTRINSIC}, {"joint", cv::CALIB_USE_INTRINSIC_GUESS}};
  for (const auto& run : runs) {
    cv::Mat K1 = ir.K.clone(), D1 = ir.D.clone(), K2 = color.K.clone(), D2 = color.D.clone(), R, T, E, F;
    const auto t0 = std::chrono::steady_clock::now();
    // imageSize only seeds intrinsics OpenCV would initialize itself; both runs start from the given ones.
    const double rms = cv::stereoCalibrate(object, a, b, K1, D1, K2, D2, ir.size, R, T, E, F, run.flags, tight);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    cv::Mat rvec;
    cv::Rodrigues(R, rvec);
    std::printf("%s.rms %.9f\n%s.rvec %.12g %.12g %.12g\n%s.t %.12g %.12g %.12g\n%s.ms %.3f\n", run.name, rms, run.name,
                rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2), run.name, T.at<double>(0), T.at<double>(1),
                T.at<double>(2), run.name, ms);
  }
  return 0;
}
