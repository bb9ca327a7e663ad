// Camera-model benchmark: stereorig against OpenCV on 640x480 cameras (left_intrinsics.yml's plumb_bob and one
// realistic camera of each other model). Prints two tables:
//   (a) accuracy of the inverse: |project(unproject(p)) - p| over every pixel centre, for stereorig's Newton
//       unprojection, cv::undistortPoints with its default criteria and with 100 iterations;
//   (b) time per million points for project, unproject and the undistortion-map build, with the ratio
//       stereorig / OpenCV.
// Usage: bench_camera [--data DIR] [--threads N] [--min-time SECONDS]
//   --data      folder holding left_intrinsics.yml (default: Debian's opencv-doc examples/data)
//   --threads   threads for cv::parallel_for_ (both libraries' map builds use it); default 1 for steady numbers
//   --min-time  time each measurement for at least this long, best of 3 (default 0.2 s)
// Exit status 0 on success, 1 on error (e.g. missing data), 2 on bad usage.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/undistort.h"

#ifndef STEREORIG_OPENCV_DATA
#define STEREORIG_OPENCV_DATA "/usr/share/doc/opencv-doc/examples/data"
#endif

namespace {

using stereorig::CameraModel;
using stereorig::ModelId;

struct BenchCamera {
  std::string label;
  CameraModel cam;
  cv::Mat K, D;
  bool fisheye() const { return cam.model() == ModelId::kEquidistant; }
};

BenchCamera Make(const std::string& label, ModelId id, const cv::Mat& K, const std::vector<double>& dist, int w,
                 int h) {
  Eigen::Matrix3d Ke;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Ke(r, c) = K.at<double>(r, c);
  BenchCamera b{label, CameraModel::FromK(id, Ke, dist, w, h), K.clone(), cv::Mat()};
  if (!dist.empty()) b.D = cv::Mat(dist, true).reshape(1, 1);
  return b;
}

std::vector<BenchCamera> Cameras(const std::string& data_dir) {
  const std::string path = data_dir + "/left_intrinsics.yml";
  cv::FileStorage fs(path, cv::FileStorage::READ);
  if (!fs.isOpened()) throw std::runtime_error("cannot open " + path);
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  const int w = static_cast<int>(fs["image_width"]), h = static_cast<int>(fs["image_height"]);
  if (K.rows != 3 || K.cols != 3 || D.total() != 5 || w <= 0 || h <= 0)
    throw std::runtime_error(path + ": unexpected contents");
  K.convertTo(K, CV_64F);
  D.convertTo(D, CV_64F);
  const std::vector<double> plumb(D.ptr<double>(), D.ptr<double>() + 5);
  const cv::Mat Kf = (cv::Mat_<double>(3, 3) << 305.0, 0, 318.4, 0, 305.0, 241.7, 0, 0, 1);
  return {Make("plumb_bob (left_intr.)", ModelId::kPlumbBob, K, plumb, w, h),
          Make("pinhole", ModelId::kPinhole, K, {}, w, h),
          Make("rational_polynomial", ModelId::kRationalPolynomial, K,
               {1.21, 0.31, 0.0009, -0.0004, 0.0043, 1.46, 0.58, 0.041}, w, h),
          Make("equidistant (120 deg)", ModelId::kEquidistant, Kf, {-0.0102, 0.0451, -0.0412, 0.0081}, w, h)};
}

// Best of 3 rounds, each repeating fn for at least min_time seconds: seconds per call.
double TimeIt(const std::function<void()>& fn, double min_time) {
  using Clock = std::chrono::steady_clock;
  fn();  // warm up
  double best = 1e300;
  for (int round = 0; round < 3; ++round) {
    int reps = 0;
    const auto t0 = Clock::now();
    double elapsed = 0;
    do {
      fn();
      ++reps;
      elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    } while (elapsed < min_time / 3);
    best = std::min(best, elapsed / reps);
  }
  return best;
}

void CvProject(const BenchCamera& c, const cv::Mat& pts, cv::Mat* uv) {
  const cv::Vec3d zero(0, 0, 0);
  if (c.fisheye())
    cv::fisheye::projectPoints(pts, *uv, zero, zero, c.K, c.D);
  else
    cv::projectPoints(pts, zero, zero, c.K, c.D, *uv);
}

// OpenCV's undistortion to the normalized plane; default_criteria: OpenCV's defaults (5 fixed iterations for the
// pinhole family, 10 iterations / 1e-8 for fisheye), otherwise exactly 100 iterations.
void CvUnproject(const BenchCamera& c, const cv::Mat& px, cv::Mat* xy, bool default_criteria) {
  const cv::TermCriteria it100(cv::TermCriteria::COUNT, 100, 0);
  if (c.fisheye()) {
    if (default_criteria)
      cv::fisheye::undistortPoints(px, *xy, c.K, c.D);
    else
      cv::fisheye::undistortPoints(px, *xy, c.K, c.D, cv::noArray(), cv::noArray(), it100);
  } else {
    if (default_criteria)
      cv::undistortPoints(px, *xy, c.K, c.D);
    else
      cv::undistortPoints(px, *xy, c.K, c.D, cv::noArray(), cv::noArray(), it100);
  }
}

struct ErrorStats {
  double max = 0, rms = 0;
  std::size_t failed = 0;  // non-finite results (stereorig: NaN for non-converged pixels)
};

// |reprojection - pixel| over all pixels, from normalized rays (x, y) at stride `stride` doubles.
template <typename ProjectFn>
ErrorStats RoundTrip(const std::vector<double>& px, const double* xy, int stride, ProjectFn project) {
  const std::size_t n = px.size() / 2;
  std::vector<double> pts(3 * n), back(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[3 * i] = xy[stride * i];
    pts[3 * i + 1] = xy[stride * i + 1];
    pts[3 * i + 2] = 1.0;
  }
  project(pts, &back);
  ErrorStats s;
  double sum2 = 0;
  std::size_t used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = std::hypot(back[2 * i] - px[2 * i], back[2 * i + 1] - px[2 * i + 1]);
    if (!std::isfinite(e)) {
      ++s.failed;
      continue;
    }
    s.max = std::max(s.max, e);
    sum2 += e * e;
    ++used;
  }
  s.rms = used ? std::sqrt(sum2 / used) : 0.0;
  return s;
}

int Run(const std::string& data_dir, int threads, double min_time) {
  cv::setNumThreads(threads);
  const std::vector<BenchCamera> cams = Cameras(data_dir);
  const int w = cams[0].cam.width(), h = cams[0].cam.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<double> px(2 * n);
  for (int v = 0, k = 0; v < h; ++v)
    for (int u = 0; u < w; ++u, ++k) {
      px[2 * k] = u;
      px[2 * k + 1] = v;
    }
  const cv::Mat px_cv(static_cast<int>(n), 1, CV_64FC2, px.data());

  std::printf("stereorig camera-model benchmark: %dx%d, OpenCV %s, %d thread(s), %zu points per call\n\n", w, h,
              CV_VERSION, cv::getNumThreads(), n);
  std::printf("(a) unproject round trip over every pixel centre, |project(unproject(p)) - p| [px]\n");
  std::printf("%-24s | %-22s | %-22s | %-22s\n", "model", "stereorig (Newton)", "cv default criteria",
              "cv 100 iterations");
  std::printf("%-24s | %-10s %-11s | %-10s %-11s | %-10s %-11s\n", "", "max", "RMS", "max", "RMS", "max", "RMS");
  std::string notes;
  for (const BenchCamera& c : cams) {
    std::vector<double> rays(3 * n);
    c.cam.UnprojectMany(px.data(), n, rays.data());
    const auto ours = RoundTrip(px, rays.data(), 3, [&](const std::vector<double>& p, std::vector<double>* out) {
      c.cam.ProjectMany(p.data(), p.size() / 3, out->data());
    });
    const auto cv_project = [&](const std::vector<double>& p, std::vector<double>* out) {
      const cv::Mat pts(static_cast<int>(p.size() / 3), 1, CV_64FC3, const_cast<double*>(p.data()));
      cv::Mat uv;
      CvProject(c, pts, &uv);
      std::copy(uv.ptr<double>(), uv.ptr<double>() + out->size(), out->begin());
    };
    cv::Mat xy_def, xy_100;
    CvUnproject(c, px_cv, &xy_def, true);
    CvUnproject(c, px_cv, &xy_100, false);
    const auto def = RoundTrip(px, xy_def.ptr<double>(), 2, cv_project);
    const auto it100 = RoundTrip(px, xy_100.ptr<double>(), 2, cv_project);
    std::printf("%-24s | %-10.2e %-11.2e | %-10.2e %-11.2e | %-10.2e %-11.2e\n", c.label.c_str(), ours.max, ours.rms,
                def.max, def.rms, it100.max, it100.rms);
    if (ours.failed || def.failed || it100.failed) {
      notes += "  " + c.label + ": non-finite results: stereorig " + std::to_string(ours.failed) + ", cv default " +
               std::to_string(def.failed) + ", cv 100 it. " + std::to_string(it100.failed) + "\n";
    }
  }
  std::printf("%s\n", notes.c_str());

  std::printf("(b) time per million points [ms]; ratio = stereorig / OpenCV (below 1: stereorig is faster)\n");
  std::printf("%-24s %-12s %10s %10s %8s   %s\n", "model", "operation", "stereorig", "OpenCV", "ratio",
              "OpenCV function");
  const double per_million = 1e3 * 1e6 / static_cast<double>(n);  // seconds per call -> ms per million points
  auto row = [&](const BenchCamera& c, const char* op, double ours, double theirs, const std::string& fn) {
    std::printf("%-24s %-12s %10.2f %10.2f %8.2f   %s\n", c.label.c_str(), op, ours * per_million, theirs * per_million,
                ours / theirs, fn.c_str());
  };
  for (const BenchCamera& c : cams) {
    const std::string ns = c.fisheye() ? "cv::fisheye::" : "cv::";
    // project: 3D points at depth 1..20 m along every pixel's ray.
    std::vector<double> rays(3 * n), uv(2 * n);
    c.cam.UnprojectMany(px.data(), n, rays.data());
    for (std::size_t i = 0; i < n; ++i) {
      const double z = 1.0 + 19.0 * static_cast<double>(i % 97) / 96.0;
      for (int k = 0; k < 3; ++k) rays[3 * i + k] *= z;
    }
    const cv::Mat pts(static_cast<int>(n), 1, CV_64FC3, rays.data());
    cv::Mat cv_uv, cv_xy;
    const double t_proj = TimeIt([&] { c.cam.ProjectMany(rays.data(), n, uv.data()); }, min_time);
    const double t_proj_cv = TimeIt([&] { CvProject(c, pts, &cv_uv); }, min_time);
    row(c, "project", t_proj, t_proj_cv, ns + "projectPoints");
    // unproject
    std::vector<double> out(3 * n);
    const double t_unproj = TimeIt([&] { c.cam.UnprojectMany(px.data(), n, out.data()); }, min_time);
    const double t_unproj_def = TimeIt([&] { CvUnproject(c, px_cv, &cv_xy, true); }, min_time);
    const double t_unproj_100 = TimeIt([&] { CvUnproject(c, px_cv, &cv_xy, false); }, min_time);
    row(c, "unproject", t_unproj, t_unproj_def,
        ns + "undistortPoints, default (" + (c.fisheye() ? "10 it. / 1e-8)" : "5 it.)"));
    row(c, "unproject", t_unproj, t_unproj_100, ns + "undistortPoints, 100 iterations");
    // undistortion map, R = I, new K = K, CV_32FC1
    const Eigen::Matrix3d K = c.cam.K();
    cv::Mat mx, my, rx, ry;
    const cv::Size size(w, h);
    const double t_map = TimeIt(
        [&] { stereorig::UndistortRectifyMap(c.cam, Eigen::Matrix3d::Identity(), K, size, &mx, &my); }, min_time);
    const double t_map_cv = TimeIt(
        [&] {
          if (c.fisheye())
            cv::fisheye::initUndistortRectifyMap(c.K, c.D, cv::Matx33d::eye(), c.K, size, CV_32FC1, rx, ry);
          else
            cv::initUndistortRectifyMap(c.K, c.D, cv::noArray(), c.K, size, CV_32FC1, rx, ry);
        },
        min_time);
    row(c, "map build", t_map, t_map_cv, ns + "initUndistortRectifyMap (CV_32FC1)");
  }

  // (c) undistorting a stream of frames: left01.jpg, plumb_bob, new K = K.
  const cv::Mat frame = cv::imread(data_dir + "/left01.jpg", cv::IMREAD_GRAYSCALE);
  if (frame.empty()) throw std::runtime_error(data_dir + "/left01.jpg: cannot read");
  const BenchCamera& c = cams[0];
  const stereorig::Undistorter undistort(c.cam, Eigen::Matrix3d::Identity(), c.cam.K(), frame.size());
  cv::Mat rx, ry, out;
  cv::initUndistortRectifyMap(c.K, c.D, cv::noArray(), c.K, frame.size(), CV_32FC1, rx, ry);
  const double t_ours = TimeIt([&] { out = undistort(frame); }, min_time);
  const double t_remap = TimeIt([&] { cv::remap(frame, out, rx, ry, cv::INTER_LINEAR); }, min_time);
  const double t_undistort = TimeIt([&] { cv::undistort(frame, out, c.K, c.D); }, min_time);
  std::printf("\n(c) undistorting one 640x480 grey frame of a stream [ms per frame], %s\n", c.label.c_str());
  std::printf("%-44s %8.3f\n", "stereorig::Undistorter (maps built once)", t_ours * 1e3);
  std::printf("%-44s %8.3f   ratio %.2f\n", "cv::remap with float maps built once", t_remap * 1e3, t_ours / t_remap);
  std::printf("%-44s %8.3f   ratio %.2f\n", "cv::undistort (maps rebuilt per call)", t_undistort * 1e3,
              t_ours / t_undistort);
  return 0;
}

[[noreturn]] void Usage(const char* argv0) {
  std::fprintf(stderr, "usage: %s [--data DIR] [--threads N] [--min-time SECONDS]\n", argv0);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = STEREORIG_OPENCV_DATA;
  int threads = 1;
  double min_time = 0.2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::printf("usage: %s [--data DIR] [--threads N] [--min-time SECONDS]\n", argv[0]);
      return 0;
    }
    if (i + 1 >= argc) Usage(argv[0]);
    const std::string v = argv[++i];
    char* end = nullptr;
    if (a == "--data") {
      data_dir = v;
    } else if (a == "--threads") {
      threads = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (*end || threads < 1) Usage(argv[0]);
    } else if (a == "--min-time") {
      min_time = std::strtod(v.c_str(), &end);
      if (*end || !(min_time > 0)) Usage(argv[0]);
    } else {
      Usage(argv[0]);
    }
  }
  try {
    return Run(data_dir, threads, min_time);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_camera: %s\n", e.what());
    return 1;
  }
}
