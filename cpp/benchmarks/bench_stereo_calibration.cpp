// Stereo calibration and rectification, OpenCV's pipeline vs ours, judged by one independent yardstick.
//   bench_stereo_calibration [--data DIR] [--ours stereo.yml]
// OpenCV: the stereo_calib sample's calls (findChessboardCorners + cornerSubPix (11,11) or (7,7),
// initCameraMatrix2D, stereoCalibrate with the sample's flags, stereoRectify). Yardstick: corners found by
// OpenCV with a (5,5) window in the original images, mapped through a rectification's R1/P1 and R2/P2 with
// cv::undistortPoints; the vertical disparity left - right should be zero. Prints "key value" lines.
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace {

struct Set {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
};

Set Corners(const std::string& dir, int window) {
  Set s;
  for (int i = 1; i <= 14; ++i) {
    std::vector<cv::Point2f> c[2];
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      const std::string path = dir + "/" + (k ? "right" : "left") + (i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
      const cv::Mat g = cv::imread(path, cv::IMREAD_GRAYSCALE);
      ok = !g.empty() && cv::findChessboardCorners(g, cv::Size(9, 6), c[k],
                                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok)
        cv::cornerSubPix(g, c[k], cv::Size(window, window), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
    }
    if (!ok) continue;
    std::vector<cv::Point3f> obj;
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 9; ++k) obj.emplace_back(k * 0.025f, r * 0.025f, 0.f);
    s.object.push_back(obj);
    s.left.push_back(c[0]);
    s.right.push_back(c[1]);
  }
  return s;
}

struct Rig {
  cv::Mat K1, D1, K2, D2, R1, R2, P1, P2;
  double rms = NAN;
};

// The stereo_calib sample's calibration and rectification.
Rig OpenCvSample(const Set& s) {
  Rig rig;
  const cv::Size size(640, 480);
  rig.K1 = cv::initCameraMatrix2D(s.object, s.left, size, 0);
  rig.K2 = cv::initCameraMatrix2D(s.object, s.right, size, 0);
  cv::Mat R, T, E, F, Q;
  rig.rms = cv::stereoCalibrate(s.object, s.left, s.right, rig.K1, rig.D1, rig.K2, rig.D2, size, R, T, E, F,
                                cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST +
                                    cv::CALIB_USE_INTRINSIC_GUESS + cv::CALIB_SAME_FOCAL_LENGTH +
                                    cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 + cv::CALIB_FIX_K4 + cv::CALIB_FIX_K5,
                                cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  cv::stereoRectify(rig.K1, rig.D1, rig.K2, rig.D2, size, R, T, rig.R1, rig.R2, rig.P1, rig.P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 1, size);
  return rig;
}

// Per-pair mean vertical disparity (RMS over pairs), overall RMS and max.
void Judge(const char* name, const Rig& rig, const Set& yard) {
  double sum_mean = 0, sum_all = 0, worst = 0;
  std::size_t n_all = 0;
  for (std::size_t i = 0; i < yard.left.size(); ++i) {
    std::vector<cv::Point2f> a, b;
    cv::undistortPoints(yard.left[i], a, rig.K1, rig.D1, rig.R1, rig.P1);
    cv::undistortPoints(yard.right[i], b, rig.K2, rig.D2, rig.R2, rig.P2);
    double mean = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double dy = static_cast<double>(a[k].y - b[k].y);
      mean += dy;
      sum_all += dy * dy;
      worst = std::max(worst, std::abs(dy));
    }
    n_all += a.size();
    mean /= static_cast<double>(a.size());
    std::printf("%s.pair%02zu_mean %.6f\n", name, i, mean);
    sum_mean += mean * mean;
  }
  std::printf("%s.pair_mean_rms %.6f\n%s.vertical_rms %.6f\n%s.vertical_max %.6f\n", name,
              std::sqrt(sum_mean / static_cast<double>(yard.left.size())), name,
              std::sqrt(sum_all / static_cast<double>(n_all)), name, worst);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = STEREORIG_OPENCV_DATA, ours;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--data") dir = argv[i + 1];
    if (a == "--ours") ours = argv[i + 1];
  }
  const Set yard = Corners(dir, 5);
  for (int window : {11, 7}) {
    const Rig rig = OpenCvSample(Corners(dir, window));
    const std::string name = "opencv" + std::to_string(window);
    std::printf("%s.rms %.6f\n", name.c_str(), rig.rms);
    Judge(name.c_str(), rig, yard);
  }
  if (!ours.empty()) {
    cv::FileStorage fs(ours, cv::FileStorage::READ);
    Rig rig;
    fs["M1"] >> rig.K1;
    fs["D1"] >> rig.D1;
    fs["M2"] >> rig.K2;
    fs["D2"] >> rig.D2;
    fs["R1"] >> rig.R1;
    fs["R2"] >> rig.R2;
    fs["P1"] >> rig.P1;
    fs["P2"] >> rig.P2;
    if (rig.K1.empty() || rig.R1.empty()) {
      std::fprintf(stderr, "%s: expected M1 D1 M2 D2 R1 R2 P1 P2\n", ours.c_str());
      return 1;
    }
    Judge("ours", rig, yard);
  }
  return 0;
}
