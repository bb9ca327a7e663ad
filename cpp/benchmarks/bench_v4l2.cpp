// V4L2 capture + decode to RGB/BGR in C++, ours against OpenCV's VideoCapture (CAP_V4L2 backend), on the same
// device and mode, one after the other in one process. benchmarks/v4l2.py runs it inside the VM.
//   bench_v4l2 DEVICE WIDTH HEIGHT FPS FRAMES [QUERY]
//   bench_v4l2 --decode WIDTH HEIGHT
// e.g. bench_v4l2 /dev/video2 640 480 30 300 "standard=NTSC". Ours runs first: it selects the analogue standard
// named in QUERY, which stays set in the driver for OpenCV's run (OpenCV cannot choose one).
// Prints one line per backend:
//   <name> frames N wall_s W cpu_s C gaps G
// cpu_s is the process's CPU time over the N frames (every thread: our capture thread decodes), gaps the frames
// missing between consecutive buffer timestamps (a gap of more than 1.5 periods).
// --decode needs no device: it times the per-frame decode alone on a synthetic YUYV frame, ours (the capture
// thread's Decode) and OpenCV's (cvtColor COLOR_YUV2BGR_YUYV, what VideoCapture runs), thread CPU ms per frame:
//   decode <name> ms M
// Run on the host and in the VM, it measures how much slower the emulated CPU runs exactly this code.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <algorithm>
#include <functional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "devices/v4l2/v4l2_decode.h"
#include "stereorig/devices/device.h"

namespace {

double Clock(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr int kWarmUp = 10;  // vivid resyncs once or twice right after STREAMON

long Gaps(const std::vector<double>& stamps, double fps) {
  long gaps = 0;
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    const double periods = (stamps[i] - stamps[i - 1]) * fps;
    if (periods > 1.5) gaps += std::lround(periods) - 1;
  }
  return gaps;
}

void Report(const char* name, long frames, double wall, double cpu, long gaps) {
  std::printf("%s frames %ld wall_s %.6f cpu_s %.6f gaps %ld\n", name, frames, wall, cpu, gaps);
  std::fflush(stdout);
}

void Ours(const std::string& device, int width, int height, double fps, long frames, const std::string& query) {
  std::string uri = "v4l2://" + device + "?width=" + std::to_string(width) + "&height=" + std::to_string(height) +
                    "&fps=" + std::to_string(fps) + "&format=YUYV&buffers=8";
  if (!query.empty()) uri += "&" + query;
  auto d = stereorig::OpenDevice(uri);
  d->Start({});
  for (int i = 0; i < kWarmUp; ++i) d->Read(2.0);
  std::vector<double> stamps;
  double checksum = 0;
  const double cpu0 = Clock(CLOCK_PROCESS_CPUTIME_ID), wall0 = Clock(CLOCK_MONOTONIC);
  for (long i = 0; i < frames; ++i) {
    auto set = d->Read(2.0);
    const stereorig::Frame& f = set->frames.at(0);
    checksum += f.data.get()[0];  // the RGB pixels are there
    stamps.push_back(f.timestamp);
  }
  const double cpu = Clock(CLOCK_PROCESS_CPUTIME_ID) - cpu0, wall = Clock(CLOCK_MONOTONIC) - wall0;
  const long dropped = static_cast<long>(d->Stats().dropped);
  const double rate = d->ActiveModes().begin()->second.fps;
  d->Close();
  Report("stereorig", frames, wall, cpu, Gaps(stamps, rate) + dropped);
  if (checksum < 0) std::puts("");
}

void OpenCv(const std::string& device, int width, int height, double fps, long frames) {
  cv::VideoCapture cap(device, cv::CAP_V4L2);
  if (!cap.isOpened()) throw std::runtime_error("OpenCV could not open " + device);
  cap.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc('Y', 'U', 'Y', 'V'));
  cap.set(cv::CAP_PROP_FRAME_WIDTH, width);
  cap.set(cv::CAP_PROP_FRAME_HEIGHT, height);
  cap.set(cv::CAP_PROP_FPS, fps);
  cv::Mat bgr;
  for (int i = 0; i < kWarmUp; ++i) cap.read(bgr);
  if (bgr.cols != width || bgr.rows != height)
    throw std::runtime_error("OpenCV delivered " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
  std::vector<double> stamps;
  double checksum = 0;
  const double cpu0 = Clock(CLOCK_PROCESS_CPUTIME_ID), wall0 = Clock(CLOCK_MONOTONIC);
  for (long i = 0; i < frames; ++i) {
    if (!cap.read(bgr)) throw std::runtime_error("OpenCV: read failed");
    checksum += bgr.data[0];
    stamps.push_back(cap.get(cv::CAP_PROP_POS_MSEC) * 1e-3);  // the buffer timestamp
  }
  const double cpu = Clock(CLOCK_PROCESS_CPUTIME_ID) - cpu0, wall = Clock(CLOCK_MONOTONIC) - wall0;
  const double rate = cap.get(cv::CAP_PROP_FPS);
  cap.release();
  Report("opencv", frames, wall, cpu, Gaps(stamps, rate > 0 ? rate : fps));
  if (checksum < 0) std::puts("");
}

// Median over 15 rounds of 10 calls, thread CPU ms per call.
double MedianMs(const std::function<void()>& fn) {
  fn();
  std::vector<double> rounds;
  for (int r = 0; r < 15; ++r) {
    const double t = Clock(CLOCK_THREAD_CPUTIME_ID);
    for (int i = 0; i < 10; ++i) fn();
    rounds.push_back((Clock(CLOCK_THREAD_CPUTIME_ID) - t) * 1e3 / 10);
  }
  std::nth_element(rounds.begin(), rounds.begin() + 7, rounds.end());
  return rounds[7];
}

void DecodeOnly(int width, int height) {
  cv::Mat yuyv(height, width, CV_8UC2);
  cv::randu(yuyv, 0, 256);
  stereorig::devices::v4l2::RawImage raw;
  raw.data = yuyv.data;
  raw.bytes = yuyv.total() * yuyv.elemSize();
  raw.width = width;
  raw.height = height;
  raw.stride = yuyv.step[0];
  raw.format = stereorig::devices::v4l2::NativeFormat::kYuyv;
  double checksum = 0;
  const double ours = MedianMs([&] {
    const stereorig::Frame f = stereorig::devices::v4l2::Decode(raw, {}, false, stereorig::StreamType::kColor);
    checksum += f.data.get()[0];
  });
  cv::Mat bgr;
  const double opencv = MedianMs([&] {
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    checksum += bgr.data[0];
  });
  std::printf("decode stereorig ms %.6f\ndecode opencv ms %.6f\n", ours, opencv);
  if (checksum < 0) std::puts("");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--decode") {
    DecodeOnly(std::atoi(argv[2]), std::atoi(argv[3]));
    return 0;
  }
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s DEVICE WIDTH HEIGHT FPS FRAMES [QUERY]\n", argv[0]);
    return 2;
  }
  const std::string device = argv[1];
  const int width = std::atoi(argv[2]), height = std::atoi(argv[3]);
  const double fps = std::atof(argv[4]);
  const long frames = std::atol(argv[5]);
  const std::string query = argc > 6 ? argv[6] : "";
  try {
    Ours(device, width, height, fps, frames, query);
    OpenCv(device, width, height, fps, frames);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_v4l2: %s\n", e.what());
    return 1;
  }
  return 0;
}
