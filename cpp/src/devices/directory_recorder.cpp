#include "stereorig/devices/recording.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace fs = std::filesystem;

DirectoryRecorder::DirectoryRecorder(const std::string& directory, bool overwrite, std::size_t max_pending)
    : directory_(directory), max_pending_(std::max<std::size_t>(1, max_pending)) {
  Require(!directory.empty(), "directory", "a path");
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw DeviceError(directory + ": cannot create the recording directory: " + ec.message());
  const fs::path csv = fs::path(directory) / "frames.csv";
  if (fs::exists(csv) && !overwrite)
    throw DeviceError(directory + ": holds a recording already (frames.csv); choose another directory or overwrite");
  csv_ = std::fopen(csv.c_str(), "w");
  if (!csv_) throw DeviceError(csv.string() + ": cannot write: " + std::strerror(errno));
  std::fprintf(csv_, "set,stream,index,timestamp,host_time,file\n");
  worker_ = std::thread([this] { Run(); });
}

DirectoryRecorder::~DirectoryRecorder() {
  try {
    Close();
  } catch (...) {
    // A destructor must not throw; Close() reported the error to callers who asked.
  }
}

void DirectoryRecorder::SetIntrinsics(StreamType stream, const CameraModel& camera) {
  const fs::path path = fs::path(directory_) / (std::string(StreamName(stream)) + ".yaml");
  SaveCamera(camera, path.string(), CalibrationFormat::kRos);
}

void DirectoryRecorder::Write(const FrameSet& set) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closing_) throw DeviceError(directory_ + ": the recorder is closed");
  changed_.wait(lock, [&] { return pending_.size() < max_pending_ || !error_.empty(); });
  if (!error_.empty()) throw DeviceError(error_);
  pending_.push_back(set);
  ++queued_;
  changed_.notify_all();
}

void DirectoryRecorder::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) {
      if (!error_.empty()) throw DeviceError(error_);
      return;
    }
    closing_ = true;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  if (csv_ && std::fclose(csv_) != 0 && error_.empty()) error_ = directory_ + "/frames.csv: write failed";
  csv_ = nullptr;
  if (!error_.empty()) throw DeviceError(error_);
}

std::int64_t DirectoryRecorder::sets_written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

void DirectoryRecorder::Run() {
  std::int64_t number = 0;
  for (;;) {
    FrameSet set;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !pending_.empty() || closing_; });
      if (pending_.empty()) return;  // closing and drained
      set = std::move(pending_.front());
      pending_.pop_front();
    }
    changed_.notify_all();
    try {
      WriteSet(set, number++);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error_.empty()) error_ = e.what();
      pending_.clear();
      changed_.notify_all();
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ++written_;
  }
}

void DirectoryRecorder::WriteSet(const FrameSet& set, std::int64_t number) {
  char name[32];
  std::snprintf(name, sizeof name, "%06lld.png", static_cast<long long>(number));
  for (const Frame& frame : set.frames) {
    // A rig's second camera records as "<stream>_1" (frames.csv and folder), so pairs survive the round trip.
    const std::string stream =
        std::string(StreamName(frame.stream)) + (frame.sensor ? "_" + std::to_string(frame.sensor) : "");
    const fs::path folder = fs::path(directory_) / stream;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw DeviceError(folder.string() + ": " + ec.message());
    cv::Mat image = frame.Mat();
    if (frame.format == PixelFormat::kRgb888) {
      cv::Mat bgr;
      cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);  // imwrite takes BGR
      image = bgr;
    } else if (image.type() != CV_16UC1 && image.type() != CV_8UC1) {
      throw DeviceError(directory_ + ": cannot record " + stream + " frames in format " +
                        PixelFormatName(frame.format) + " (decode them to RGB or grey first)");
    }
    const fs::path file = folder / name;
    if (!cv::imwrite(file.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1}))
      throw DeviceError(file.string() + ": cannot write the PNG");
    const std::string relative = stream + "/" + name;
    if (std::fprintf(csv_, "%lld,%s,%lld,%.9f,%.9f,%s\n", static_cast<long long>(number), stream.c_str(),
                     static_cast<long long>(frame.index), frame.timestamp, frame.host_time, relative.c_str()) < 0)
      throw DeviceError(directory_ + "/frames.csv: write failed");
  }
}

}  // namespace stereorig
