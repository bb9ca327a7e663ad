// Corner accuracy measured through calibration: cv::calibrateCamera (default flags, plumb_bob) on the corners
// of OpenCV's sample pipeline (cornerSubPix (11,11) and (7,7)), of each refiner variant, and of Detect();
// prints RMS, worst view and detection time per image for Debian opencv-doc's left*.jpg and right*.jpg.
//   bench_detect [--data DIR] [--variants]
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "corner_refine.h"
#include "detect_internal.h"
#include "stereorig/calib/detect.h"
#include "stereorig/calib/target.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace ci = stereorig::calib_internal;

struct Fit {
  double rms = NAN, worst = NAN;
  int worst_view = -1;
};

// cv::calibrateCamera on one corner set per image; per-view RMS as OpenCV's calibration sample computes it.
Fit Calibrate(const std::vector<std::vector<cv::Point2f>>& corners, const std::vector<std::vector<int>>& ids,
              const stereorig::Target& target, cv::Size size) {
  std::vector<std::vector<cv::Point3f>> obj;
  for (const auto& view_ids : ids) {
    std::vector<cv::Point3f> o;
    for (const auto& p : target.ObjectPoints(view_ids))
      o.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f);
    obj.push_back(o);
  }
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  Fit fit;
  fit.rms = cv::calibrateCamera(obj, corners, size, K, dist, rvecs, tvecs);
  fit.worst = 0;
  for (size_t v = 0; v < obj.size(); ++v) {
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj[v], rvecs[v], tvecs[v], K, dist, proj);
    const double e = cv::norm(corners[v], proj, cv::NORM_L2) / std::sqrt(static_cast<double>(proj.size()));
    if (e > fit.worst) {
      fit.worst = e;
      fit.worst_view = static_cast<int>(v);
    }
  }
  return fit;
}

std::vector<std::vector<int>> FullIds(size_t views, int n) {
  std::vector<int> ids(static_cast<size_t>(n));
  std::iota(ids.begin(), ids.end(), 0);
  return std::vector<std::vector<int>>(views, ids);
}

std::vector<cv::Point2f> ToCv(const std::vector<Eigen::Vector2d>& p) {
  std::vector<cv::Point2f> out;
  for (const auto& q : p) out.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  return out;
}

void Print(const char* set, const char* name, const Fit& f, double ms) {
  std::printf("%-6s %-34s RMS %.4f px  worst view %.4f px (#%d)", set, name, f.rms, f.worst, f.worst_view);
  if (ms >= 0) std::printf("  %.1f ms/image", ms);
  std::printf("\n");
}

void RunSet(const std::string& data, const char* set, bool variants) {
  const stereorig::Target target = stereorig::Target::Chessboard(9, 6, 0.025);
  std::vector<cv::Mat> images;
  for (int k = 1; k <= 14; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "/%s%02d.jpg", set, k);
    cv::Mat im = cv::imread(data + name, cv::IMREAD_GRAYSCALE);
    if (!im.empty()) images.push_back(im);
  }
  if (images.empty()) {
    std::printf("%s: no images in %s\n", set, data.c_str());
    return;
  }
  const cv::Size size = images[0].size();
  const auto ids = FullIds(images.size(), target.CornerCount());
  // OpenCV's sample pipeline with a fixed window.
  for (int win : {11, 7}) {
    std::vector<std::vector<cv::Point2f>> corners;
    const auto t0 = Clock::now();
    for (const auto& im : images) {
      std::vector<cv::Point2f> c;
      cv::findChessboardCorners(im, cv::Size(9, 6), c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      cv::cornerSubPix(im, c, cv::Size(win, win), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.0001));
      corners.push_back(c);
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / images.size();
    // OpenCV's order need not be canonical, but within one camera cv::calibrateCamera does not care.
    char label[64];
    std::snprintf(label, sizeof label, "opencv classic+cornerSubPix(%d,%d)", win, win);
    Print(set, label, Calibrate(corners, ids, target, size), ms);
  }
  // Ours, end to end.
  {
    const auto t0 = Clock::now();
    const auto dets = stereorig::DetectMany(images, target, {}, 1);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / images.size();
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<std::vector<int>> det_ids;
    for (const auto& d : dets) {
      if (!d.found) continue;
      corners.push_back(ToCv(d.points));
      det_ids.push_back(d.ids);
    }
    Print(set, "stereorig Detect (1 thread)", Calibrate(corners, det_ids, target, size), ms);
    const auto t1 = Clock::now();
    stereorig::DetectMany(images, target, {}, 0);
    std::printf("%-6s DetectMany all threads: %.1f ms/image\n", set,
                std::chrono::duration<double, std::milli>(Clock::now() - t1).count() / images.size());
  }
  if (!variants) return;
  // Refiner variants on the same starting corners (each detector separately).
  for (const char* det : {"sb", "classic"}) {
    std::vector<std::vector<Eigen::Vector2d>> start;
    std::vector<ci::GreyImages> greys;
    stereorig::DetectOptions only;
    only.use_sb = std::strcmp(det, "sb") == 0;
    only.use_classic = !only.use_sb;
    for (const auto& im : images) {
      greys.push_back(ci::PrepareGrey(im));
      const auto cands = ci::FindChessboardCandidates(greys.back(), target, only);
      start.push_back(cands.empty() ? std::vector<Eigen::Vector2d>() : cands[0].points);
    }
    {
      std::vector<std::vector<cv::Point2f>> corners;
      for (const auto& s : start) corners.push_back(ToCv(s));
      char label[64];
      std::snprintf(label, sizeof label, "%s unrefined", det);
      Print(set, label, Calibrate(corners, ids, target, size), -1);
    }
    struct Variant {
      ci::RefineMethod method;
      const char* name;
      double fraction, presmooth, sigma_ratio;
    };
    // Measured 2026-12-12 (see the report): symmetry f = 0.7 best; a bent reflection (6 more unknowns for lens
    // curvature) and a 0.8 px pre-smoothing were tried and were worse.
    const Variant list[] = {
        {ci::RefineMethod::kCornerSubPix, "cornerSubPix", 0.25, 0.0, 0.5},
        {ci::RefineMethod::kCornerSubPix, "cornerSubPix", 0.3, 0.0, 0.5},
        {ci::RefineMethod::kSaddle, "saddle", 0.4, 0.0, 0.5},
        {ci::RefineMethod::kSymmetry, "symmetry", 0.5, 0.0, 0.5},
        {ci::RefineMethod::kSymmetry, "symmetry", 0.7, 0.0, 0.5},
        {ci::RefineMethod::kSymmetry, "symmetry", 0.7, 0.8, 0.5},
        {ci::RefineMethod::kSymmetry, "symmetry", 0.9, 0.0, 0.5},
        {ci::RefineMethod::kSymmetry, "symmetry", 0.7, 0.0, 0.35},
    };
    for (const auto& v : list) {
      std::vector<std::vector<cv::Point2f>> corners;
      const auto t0 = Clock::now();
      for (size_t k = 0; k < images.size(); ++k) {
        std::vector<Eigen::Vector2d> p = start[k];
        ci::RefineSettings s;
        s.method = v.method;
        s.presmooth_sigma = v.presmooth;
        s.sigma_ratio = v.sigma_ratio;
        const auto prepared = ci::PrepareRefineImage(greys[k].grey32, s.presmooth_sigma);
        stereorig::DetectOptions o;
        ci::Refine(prepared, p, ci::WindowRadii(p, ids[k], 9, 6, v.fraction, o), s);
        corners.push_back(ToCv(p));
      }
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / images.size();
      char label[80];
      std::snprintf(label, sizeof label, "%s %s f=%.2f s=%.1f g=%.2f", det, v.name, v.fraction, v.presmooth,
                    v.sigma_ratio);
      Print(set, label, Calibrate(corners, ids, target, size), ms);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = STEREORIG_OPENCV_DATA;
  bool variants = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--data") == 0 && i + 1 < argc) data = argv[++i];
    if (std::strcmp(argv[i], "--variants") == 0) variants = true;
  }
  for (const char* set : {"left", "right"}) RunSet(data, set, variants);
  return 0;
}
