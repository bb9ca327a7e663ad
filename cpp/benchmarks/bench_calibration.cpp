// Calibration solve speed: stereorig::CalibrateCamera vs cv::calibrateCamera (default flags) on the same corners,
// in the same process. Prints one "key value" line per figure; benchmarks/calibration.py formats the table.
//   bench_calibration [--data DIR] [--repeat N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "stereorig/calib/calibrate.h"
#include "stereorig/camera/rotation.h"

namespace {

using Clock = std::chrono::steady_clock;
using stereorig::CameraModel;
using stereorig::ModelId;

template <typename F>
double MedianMs(int repeat, F&& f) {
  std::vector<double> ms;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

struct Corners {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  std::vector<std::vector<Eigen::Vector3d>> object_e;
  std::vector<std::vector<Eigen::Vector2d>> image_e;
  void Add(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img) {
    object.push_back(obj);
    image.push_back(img);
    object_e.emplace_back();
    image_e.emplace_back();
    for (const auto& p : obj) object_e.back().emplace_back(p.x, p.y, p.z);
    for (const auto& p : img) image_e.back().emplace_back(p.x, p.y);
  }
};

std::vector<cv::Point3f> Board() {
  std::vector<cv::Point3f> obj;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) obj.emplace_back(c * 0.025f, r * 0.025f, 0.f);
  return obj;
}

Corners OpenCvCorners(const std::string& dir, const char* side, int window = 11) {
  Corners c;
  for (int i = 1; i <= 14; ++i) {
    const cv::Mat gray =
        cv::imread(dir + "/" + side + (i < 10 ? "0" : "") + std::to_string(i) + ".jpg", cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> pts;
    if (gray.empty() || !cv::findChessboardCorners(gray, cv::Size(9, 6), pts)) continue;
    cv::cornerSubPix(gray, pts, cv::Size(window, window), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
    c.Add(Board(), pts);
  }
  return c;
}

Corners Synthetic(int n) {
  const CameraModel cam(ModelId::kPlumbBob, 1280, 960,
                        {1060.0, 1058.0, 642.0, 481.0, -0.28, 0.09, 0.001, -0.0005, -0.01});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.6, 0.6), dist(0.3, 0.7), shift(-0.1, 0.1);
  std::normal_distribution<double> noise(0, 0.2);
  Corners c;
  const std::vector<cv::Point3f> board = Board();
  while (static_cast<int>(c.image.size()) < n) {
    const Eigen::Matrix3d R = stereorig::EulerToMatrix(angle(rng), angle(rng), angle(rng) * 0.5);
    const Eigen::Vector3d t = Eigen::Vector3d(shift(rng), shift(rng), dist(rng)) - R * Eigen::Vector3d(0.1, 0.0625, 0);
    std::vector<cv::Point2f> img;
    for (const auto& X : board) {
      Eigen::Vector2d uv;
      if (!cam.Project(R * Eigen::Vector3d(X.x, X.y, X.z) + t, &uv) || uv.x() < 0 || uv.y() < 0 || uv.x() > 1279 ||
          uv.y() > 959)
        break;
      img.emplace_back(static_cast<float>(uv.x() + noise(rng)), static_cast<float>(uv.y() + noise(rng)));
    }
    if (img.size() == board.size()) c.Add(board, img);
  }
  return c;
}

// with_opencv = false: OpenCV's dense Levenberg-Marquardt is cubic in the number of views (minutes at 500).
void Compare(const char* name, const Corners& c, cv::Size size, int repeat, bool with_opencv = true) {
  double cv_rms = NAN, our_rms = 0, cv_ms = NAN, cv_worst = NAN, our_worst = 0;
  if (with_opencv)
    cv_ms = MedianMs(repeat, [&] {
      cv::Mat K, d, si, se, per_view;
      std::vector<cv::Mat> r, t;
      cv_rms = cv::calibrateCamera(c.object, c.image, size, K, d, r, t, si, se, per_view);
      cv::minMaxLoc(per_view, nullptr, &cv_worst);
    });
  const double our_ms = MedianMs(repeat, [&] {
    const stereorig::CameraCalibrationResult r =
        stereorig::CalibrateCamera(c.object_e, c.image_e, size.width, size.height);
    our_rms = r.rms;
    our_worst = *std::max_element(r.per_view_rms.begin(), r.per_view_rms.end());
  });
  std::printf("%s.views %zu\n%s.opencv_ms %.3f\n%s.ours_ms %.3f\n%s.opencv_rms %.6f\n%s.ours_rms %.6f\n", name,
              c.image.size(), name, cv_ms, name, our_ms, name, cv_rms, name, our_rms);
  std::printf("%s.opencv_worst %.6f\n%s.ours_worst %.6f\n", name, cv_worst, name, our_worst);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = STEREORIG_OPENCV_DATA;
  int repeat = 15;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--data")
      dir = argv[i + 1];
    else if (a == "--repeat")
      repeat = std::stoi(argv[i + 1]);
  }
  Compare("left", OpenCvCorners(dir, "left"), cv::Size(640, 480), repeat);
  Compare("right", OpenCvCorners(dir, "right"), cv::Size(640, 480), repeat);
  // OpenCV's best fixed sub-pixel window on these squares.
  Compare("left7", OpenCvCorners(dir, "left", 7), cv::Size(640, 480), repeat);
  Compare("right7", OpenCvCorners(dir, "right", 7), cv::Size(640, 480), repeat);
  Compare("synthetic50", Synthetic(50), cv::Size(1280, 960), 3);
  Compare("synthetic500", Synthetic(500), cv::Size(1280, 960), 3, false);
  return 0;
}
