#include "stereorig/devices/recording.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc 2.28+)
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereorig/camera/io.h"
#include "stereorig/core/atomic_file.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace fs = std::filesystem;

DirectoryRecorder::DirectoryRecorder(const std::string& directory, bool overwrite, std::size_t max_pending)
    : directory_(directory), max_pending_(std::max<std::size_t>(1, max_pending)) {
  Require(!directory.empty(), "directory", "a path");
  Require(directory.find('\0') == std::string::npos, "directory", "a path without NUL bytes");
  std::error_code ec;
  const bool has_recording = fs::exists(fs::path(directory) / "frames.csv", ec);
  if (has_recording && !overwrite)
    throw DeviceError(directory + ": holds a recording already (frames.csv); choose another directory or overwrite");
  if (has_recording) {
    // The new recording grows beside the old one, which stays whole until the first new set is complete.
    fs::path target = fs::absolute(fs::path(directory)).lexically_normal();
    if (target.filename().empty()) target = target.parent_path();  // "rec/"
    std::string pattern = (target.parent_path() / ("." + target.filename().string() + ".recording-XXXXXX")).string();
    if (!::mkdtemp(pattern.data()))
      throw DeviceError(directory +
                        ": cannot create a folder beside it for the new recording: " + std::strerror(errno));
    fs::permissions(pattern, fs::status(target, ec).permissions(), ec);  // mkdtemp's 0700 would replace them
    writing_dir_ = pattern;
    swap_pending_ = true;
  } else {
    fs::create_directories(directory, ec);
    if (ec) throw DeviceError(directory + ": cannot create the recording directory: " + ec.message());
    writing_dir_ = directory;
  }
  const fs::path csv = fs::path(writing_dir_) / "frames.csv";
  csv_ = std::fopen(csv.c_str(), "w");
  if (!csv_) {
    const int e = errno;
    if (swap_pending_) fs::remove_all(writing_dir_, ec);
    throw DeviceError(csv.string() + ": cannot write: " + std::strerror(e));
  }
  if (std::fputs("set,stream,index,timestamp,host_time,file\n", csv_) < 0 || std::fflush(csv_) != 0) {
    const int e = errno;
    std::fclose(csv_);
    csv_ = nullptr;
    if (swap_pending_) fs::remove_all(writing_dir_, ec);
    throw DeviceError(csv.string() + ": cannot write: " + std::strerror(e));
  }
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
  std::lock_guard<std::mutex> lock(mutex_);  // the worker may be swapping the staging folder in
  const fs::path path = fs::path(writing_dir_) / (std::string(StreamName(stream)) + ".yaml");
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
  if (csv_) {
    const bool ok = std::fflush(csv_) == 0 && ::fsync(::fileno(csv_)) == 0;
    const int e = errno;
    if ((std::fclose(csv_) != 0 || !ok) && error_.empty())
      error_ = writing_dir_ + "/frames.csv: write failed: " + std::strerror(e);
  }
  csv_ = nullptr;
  if (swap_pending_) {  // no set was completed: the old recording stays, the unfinished new one goes
    std::error_code ec;
    fs::remove_all(writing_dir_, ec);
    swap_pending_ = false;
  }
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
  std::string lines;
  for (const Frame& frame : set.frames) {
    // A rig's second camera records as "<stream>_1" (frames.csv and folder), so pairs survive the round trip.
    const std::string stream =
        std::string(StreamName(frame.stream)) + (frame.sensor ? "_" + std::to_string(frame.sensor) : "");
    const fs::path folder = fs::path(writing_dir_) / stream;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw DeviceError(folder.string() + ": " + ec.message());
    cv::Mat image = frame.Mat();
    if (frame.format == PixelFormat::kRgb888) {
      cv::Mat bgr;
      cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);  // imencode takes BGR
      image = bgr;
    } else if (image.type() != CV_16UC1 && image.type() != CV_8UC1) {
      throw DeviceError(directory_ + ": cannot record " + stream + " frames in format " +
                        PixelFormatName(frame.format) + " (decode them to RGB or grey first)");
    }
    std::vector<uchar> png;
    if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 1}))
      throw DeviceError(directory_ + ": cannot encode a " + stream + " frame as PNG");
    // Whole or absent (no fsync per frame: frames.csv, synced once a second, is what makes a set count).
    const fs::path file = folder / name;
    WriteFileAtomically(file.string(), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()),
                        /*sync=*/false);
    char line[512];
    const std::string relative = stream + "/" + name;
    std::snprintf(line, sizeof line, "%lld,%s,%lld,%.9f,%.9f,%s\n", static_cast<long long>(number), stream.c_str(),
                  static_cast<long long>(frame.index), frame.timestamp, frame.host_time, relative.c_str());
    lines += line;
  }
  // The set's lines in one write, flushed now: a killed recorder loses at most the set being written.
  if (std::fwrite(lines.data(), 1, lines.size(), csv_) != lines.size() || std::fflush(csv_) != 0)
    throw DeviceError(writing_dir_ + "/frames.csv: write failed: " + std::strerror(errno));
  const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (swap_pending_ || now - last_sync_ >= 1.0) {
    if (::fsync(::fileno(csv_)) != 0)
      throw DeviceError(writing_dir_ + "/frames.csv: write failed (fsync): " + std::strerror(errno));
    last_sync_ = now;
  }
  if (swap_pending_) SwapInNewRecording();
}

void DirectoryRecorder::SwapInNewRecording() {
  std::lock_guard<std::mutex> lock(mutex_);
  // One atomic exchange: the folder's name holds the old recording or the new one, never neither.
  if (::renameat2(AT_FDCWD, writing_dir_.c_str(), AT_FDCWD, directory_.c_str(), RENAME_EXCHANGE) != 0)
    throw DeviceError(directory_ + ": cannot replace the old recording with the new one: " + std::strerror(errno));
  std::error_code ec;
  fs::remove_all(writing_dir_, ec);  // the staging name now holds the old recording
  writing_dir_ = directory_;
  swap_pending_ = false;
}

}  // namespace stereorig
