// playback:///DIR[?speed=1&loop=0]: a recording in the portable format, replayed through the device API.
// speed > 0 paces frame sets by their recorded host times (1 = real time, 2 = twice as fast); speed <= 0 plays as
// fast as the reader takes them, and never drops: the player waits while the read queue is full.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/backend.h"
#include "devices/frame_assembler.h"
#include "devices/frames.h"
#include "devices/options.h"
#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/recording_index.h"

namespace stereorig::devices {
namespace {

namespace fs = std::filesystem;

// The pixel format a recorded PNG of `stream` replays as.
PixelFormat FormatOf(StreamType stream, const cv::Mat& image) {
  if (stream == StreamType::kDepth) return PixelFormat::kDepth1mm;
  if (image.type() == CV_8UC3) return PixelFormat::kRgb888;
  return image.depth() == CV_16U ? PixelFormat::kGray16 : PixelFormat::kGray8;
}

class PlaybackDevice : public Device {
 public:
  PlaybackDevice(const Uri& uri, const DeviceOptions& options) : assembler_(uri.text) {
    OptionReader reader(options, uri.text);
    speed_ = reader.Double("speed", 1.0);
    loop_ = reader.Bool("loop", false);
    reader.RequireAllUsed();
    Require(std::isfinite(speed_), "speed", "a finite number (1 = real time, <= 0 = as fast as read)");
    index_ = ReadRecordingIndex(uri.target);
    info_.uri = uri.text;
    info_.backend = "playback";
    info_.name = "recording " + fs::path(uri.target).filename().string();
    info_.vendor = "stereorig";
    if (!index_.warning.empty()) info_.warnings.push_back(index_.warning);
    for (StreamType type : index_.streams) {
      const RecordedFrame* first = nullptr;
      std::vector<double> stamps;
      for (const RecordedSet& set : index_.sets)
        for (const RecordedFrame& f : set.frames)
          if (f.stream == type && f.sensor == 0) {
            if (!first) first = &f;
            stamps.push_back(f.timestamp);
          }
      const cv::Mat image = cv::imread(first->file, cv::IMREAD_UNCHANGED);
      if (image.empty()) throw DeviceError(first->file + ": cannot read the recorded image");
      VideoMode mode{image.cols, image.rows, 0, FormatOf(type, image)};
      std::vector<double> steps;
      for (std::size_t i = 1; i < stamps.size(); ++i)
        if (stamps[i] > stamps[i - 1]) steps.push_back(stamps[i] - stamps[i - 1]);
      if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
        mode.fps = std::round(100.0 / steps[steps.size() / 2]) / 100.0;  // the recorded rate, to 0.01 fps
      }
      info_.streams.push_back(StreamInfo{type, {mode}, mode});
      const fs::path yaml = fs::path(uri.target) / (std::string(StreamName(type)) + ".yaml");
      if (fs::is_regular_file(yaml)) intrinsics_[type] = LoadCamera(yaml.string());
    }
  }

  ~PlaybackDevice() override { Close(); }

  const DeviceInfo& Info() const override { return info_; }

  void Start(const StartOptions& options) override {
    if (streaming_) throw DeviceError(info_.uri + ": already streaming (stop() first)");
    started_.clear();
    active_.clear();
    for (const StreamInfo& s : info_.streams) {
      const bool wanted = options.streams.empty() || options.streams.count(s.type);
      if (!wanted) continue;
      const auto req = options.streams.find(s.type);
      active_[s.type] =
          req == options.streams.end() ? s.default_mode : SelectMode(s.modes, req->second, info_.uri, s.type);
      started_.push_back(s.type);
    }
    for (const auto& [type, req] : options.streams)
      if (!info_.Find(type)) throw DeviceError(info_.uri + ": the recording has no " + StreamName(type) + " stream");
    if (options.registration || options.sync || options.mirror)
      throw DeviceError(info_.uri + ": a recording replays what was recorded (no registration, sync or mirror)");
    latest_ = options.latest;
    queue_size_ = std::max<std::size_t>(1, options.queue_size);
    assembler_.Reset(started_, options.latest, queue_size_);
    sets_read_ = 0;
    stop_ = false;
    streaming_ = true;
    worker_ = std::thread([this] { Run(); });
  }

  void Stop() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
    if (streaming_) assembler_.Stop();
    streaming_ = false;
  }

  bool IsStreaming() const override { return streaming_; }
  std::map<StreamType, VideoMode> ActiveModes() const override { return active_; }

  std::optional<FrameSet> Read(double timeout_s) override {
    std::optional<FrameSet> set = assembler_.Pop(timeout_s);
    if (set) {
      ++sets_read_;
      wake_.notify_all();  // the player may be waiting for room in the queue
    }
    return set;
  }

  DeviceStats Stats() const override { return assembler_.Stats(); }

  CameraModel Intrinsics(StreamType stream) const override {
    const auto it = intrinsics_.find(stream);
    if (it != intrinsics_.end()) return it->second;
    throw DeviceError(info_.uri + ": the recording has no " + StreamName(stream) +
                      ".yaml (record with intrinsics, "
                      "or calibrate the camera)");
  }

  void Close() override { Stop(); }

 private:
  // Waits until `deadline` (paced) or until the queue has room (as fast as read); false when stopped.
  bool WaitTurn(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (speed_ > 0) return !wake_.wait_until(lock, deadline, [&] { return stop_; });
    wake_.wait(lock, [&] {
      if (stop_ || latest_) return true;
      return assembler_.Stats().frame_sets - sets_read_.load() < static_cast<std::int64_t>(queue_size_);
    });
    return !stop_;
  }

  Frame Load(const RecordedFrame& rec) const {
    const cv::Mat image = cv::imread(rec.file, cv::IMREAD_UNCHANGED);
    const VideoMode& mode = active_.at(rec.stream);
    if (image.empty() || image.cols != mode.width || image.rows != mode.height)
      throw DeviceError(rec.file + ": unreadable, or not " + std::to_string(mode.width) + "x" +
                        std::to_string(mode.height) + " like the stream's first frame");
    std::uint8_t* pixels = nullptr;
    Frame frame = AllocateFrame(rec.stream, mode.format, image.cols, image.rows, &pixels);
    cv::Mat out = frame.Mat();
    if (mode.format == PixelFormat::kRgb888) {
      if (image.type() != CV_8UC3) throw DeviceError(rec.file + ": expected an 8-bit colour PNG");
      cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
    } else {
      if (image.type() != out.type()) throw DeviceError(rec.file + ": pixel type differs from the stream's");
      image.copyTo(out);
    }
    frame.index = rec.index;
    frame.sensor = rec.sensor;
    frame.timestamp = rec.timestamp;
    frame.host_time = MonotonicSeconds();
    return frame;
  }

  void Run() {
    try {
      do {
        const auto start = std::chrono::steady_clock::now();
        const double first = index_.sets.front().frames.front().host_time;
        for (const RecordedSet& set : index_.sets) {
          const double offset = speed_ > 0 ? (set.frames.front().host_time - first) / speed_ : 0.0;
          const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                            std::chrono::duration<double>(offset));
          if (!WaitTurn(deadline)) return;
          // Recorded sets are complete (a rig's holds both cameras' frames of one stream): hand them over whole.
          FrameSet out;
          for (const RecordedFrame& rec : set.frames)
            if (std::find(started_.begin(), started_.end(), rec.stream) != started_.end())
              out.frames.push_back(Load(rec));
          for (const Frame& f : out.frames)
            if (const Frame* left = f.sensor == 1 ? out.Find(f.stream, 0) : nullptr)
              out.skew = f.timestamp - left->timestamp;
          if (!out.frames.empty()) assembler_.PushSet(std::move(out));
        }
      } while (loop_);
      assembler_.Finish();
    } catch (const std::exception& e) {
      assembler_.Fail(e.what());
    }
  }

  RecordingIndex index_;
  DeviceInfo info_;
  std::map<StreamType, CameraModel> intrinsics_;
  double speed_ = 1.0;
  bool loop_ = false;
  FrameAssembler assembler_;
  std::vector<StreamType> started_;
  std::map<StreamType, VideoMode> active_;
  bool latest_ = false;
  std::size_t queue_size_ = 16;
  std::atomic<std::int64_t> sets_read_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = true;
  bool streaming_ = false;
  std::thread worker_;
};

}  // namespace

Backend MakePlaybackBackend() {
  Backend b;
  b.scheme = "playback";
  b.detail = "portable recordings (PNG + frames.csv), OpenCV " CV_VERSION;
  b.list = [] { return std::vector<DeviceInfo>{}; };  // recordings open by path, they are not enumerated
  b.open = [](const Uri& uri, const DeviceOptions& options) -> std::unique_ptr<Device> {
    if (uri.target.empty())
      throw InvalidArgument("uri: expected playback:///path/to/recording, got '" + uri.text + "'");
    return std::make_unique<PlaybackDevice>(uri, options);
  };
  return b;
}

}  // namespace stereorig::devices
