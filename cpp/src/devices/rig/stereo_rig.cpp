// stereo://?left=URI&right=URI[&tolerance=S&clock=device|host&calibration=FILE]: two cameras as one device.
// Each side runs its own device in queue mode; a reader thread per side feeds a pairing step that matches the
// oldest waiting frame sets whose timestamps differ by at most `tolerance` (default: half the left stream's frame
// period) and drops the older one of a pair that does not match (counted as unpaired). A pair is one FrameSet:
// the left frames with sensor 0, the right ones with sensor 1, and skew = right - left timestamp. With a stereo
// calibration file the colour (or IR) images come out rectified (Bouguet, as stereo_rectify), a copy.
#include <atomic>
#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "devices/backend.h"
#include "devices/frame_assembler.h"
#include "devices/options.h"
#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/rectify.h"

namespace stereorig::devices {
namespace {

class StereoRig : public Device {
 public:
  StereoRig(const Uri& uri, const DeviceOptions& options) : assembler_(uri.text) {
    OptionReader reader(options, uri.text);
    const std::string left = reader.String("left", "");
    const std::string right = reader.String("right", "");
    tolerance_ = reader.Double("tolerance", 0.0);
    const std::string clock = reader.String("clock", "device");
    const std::string calibration = reader.String("calibration", "");
    reader.RequireAllUsed();
    Require(!left.empty() && !right.empty(), "uri",
            "stereo://?left=<uri>&right=<uri> (percent-encode '&' and '?' inside them), got '" + uri.text + "'");
    Require(clock == "device" || clock == "host", "clock", "'device' (kernel/driver timestamps) or 'host'");
    Require(tolerance_ >= 0 && std::isfinite(tolerance_), "tolerance", "seconds >= 0 (0: half a frame period)");
    host_clock_ = clock == "host";
    sides_[0].device = OpenDevice(left);
    sides_[1].device = OpenDevice(right);
    if (!calibration.empty()) {
      const Calibration calib = LoadCalibration(calibration);
      if (calib.cameras.size() < 2 || calib.cam_from_prev.empty())
        throw InvalidArgument("calibration: " + calibration + " is not a stereo calibration (two cameras and R, T)");
      rectifier_ = std::make_unique<StereoRectifier>(calib.cameras[0], calib.cameras[1], calib.cam_from_prev[0]);
    }
    info_ = sides_[0].device->Info();
    info_.uri = uri.text;
    info_.backend = "stereo";
    info_.name = "stereo rig (" + sides_[0].device->Info().name + " + " + sides_[1].device->Info().name + ")";
  }

  ~StereoRig() override { Close(); }

  const DeviceInfo& Info() const override { return info_; }

  void Start(const StartOptions& options) override {
    if (streaming_) throw DeviceError(info_.uri + ": already streaming (stop() first)");
    StartOptions side = options;
    side.latest = false;  // the pairing needs every set; latest applies to the pairs
    side.queue_size = 8;
    sides_[0].device->Start(side);
    try {
      sides_[1].device->Start(side);
    } catch (...) {
      sides_[0].device->Stop();
      throw;
    }
    std::vector<StreamType> streams;
    for (const auto& [type, mode] : sides_[0].device->ActiveModes()) streams.push_back(type);
    double fps = 0;
    for (const auto& [type, mode] : sides_[0].device->ActiveModes()) fps = std::max(fps, mode.fps);
    tolerance_used_ = tolerance_ > 0 ? tolerance_ : (fps > 0 ? 0.5 / fps : 0.0167);
    assembler_.Reset(streams, options.latest, options.queue_size);
    for (Side& s : sides_) s.waiting.clear(), s.ended = false;
    unpaired_ = 0;
    stop_ = false;
    streaming_ = true;
    for (int i = 0; i < 2; ++i) sides_[i].reader = std::thread([this, i] { ReadSide(i); });
  }

  void Stop() override {
    stop_ = true;
    for (Side& s : sides_)
      if (s.device) s.device->Stop();  // wakes the readers
    for (Side& s : sides_)
      if (s.reader.joinable()) s.reader.join();
    if (streaming_) assembler_.Stop();
    streaming_ = false;
  }

  bool IsStreaming() const override { return streaming_; }
  std::map<StreamType, VideoMode> ActiveModes() const override { return sides_[0].device->ActiveModes(); }
  std::optional<FrameSet> Read(double timeout_s) override { return assembler_.Pop(timeout_s); }

  DeviceStats Stats() const override {
    DeviceStats s = assembler_.Stats();
    s.unpaired += unpaired_.load();
    return s;
  }

  CameraModel Intrinsics(StreamType stream) const override {
    return sides_[0].device->Intrinsics(stream);  // the left camera (sensor 0)
  }

  void Close() override {
    Stop();
    for (Side& s : sides_)
      if (s.device) s.device->Close();
  }

 private:
  struct Side {
    std::unique_ptr<Device> device;
    std::thread reader;
    std::deque<FrameSet> waiting;
    bool ended = false;
  };

  double TimeOf(const FrameSet& set) const {
    return host_clock_ ? set.frames.front().host_time : set.frames.front().timestamp;
  }

  void ReadSide(int i) {
    Side& side = sides_[i];
    while (!stop_) {
      std::optional<FrameSet> set;
      try {
        set = side.device->Read(0.5);
      } catch (const DeviceTimeout&) {
        continue;
      } catch (const DeviceError& e) {
        if (!stop_) assembler_.Fail(std::string(i == 0 ? "left" : "right") + " camera: " + e.what());
        return;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      if (!set) {
        side.ended = true;
        FinishIfOver();
        return;
      }
      for (Frame& f : set->frames) f.sensor = i;
      side.waiting.push_back(std::move(*set));
      Pair();
      FinishIfOver();
    }
  }

  // A side that ended and has nothing left waiting can never complete another pair (mutex_ held).
  void FinishIfOver() {
    for (const Side& s : sides_)
      if (s.ended && s.waiting.empty()) {
        assembler_.Finish();
        return;
      }
  }

  // Matches the oldest waiting sets of both sides (mutex_ held).
  void Pair() {
    auto& left = sides_[0].waiting;
    auto& right = sides_[1].waiting;
    while (!left.empty() && !right.empty()) {
      const double skew = TimeOf(right.front()) - TimeOf(left.front());
      if (std::abs(skew) > tolerance_used_) {
        (skew < 0 ? right : left).pop_front();  // the older one has no partner
        ++unpaired_;
        continue;
      }
      FrameSet pair;
      pair.skew = skew;
      pair.frames = std::move(left.front().frames);
      for (Frame& f : right.front().frames) pair.frames.push_back(std::move(f));
      left.pop_front();
      right.pop_front();
      if (rectifier_) Rectify(&pair);
      assembler_.PushSet(std::move(pair));
    }
    // A side running ahead of the other keeps only a bounded backlog.
    for (auto* q : {&left, &right})
      while (q->size() > 16) q->pop_front(), ++unpaired_;
  }

  void Rectify(FrameSet* pair) const {
    for (StreamType type : {StreamType::kColor, StreamType::kIr}) {
      Frame* l = const_cast<Frame*>(pair->Find(type, 0));
      Frame* r = const_cast<Frame*>(pair->Find(type, 1));
      if (!l || !r) continue;
      auto [lr, rr] = (*rectifier_)(l->Mat(), r->Mat());
      for (auto [frame, image] : {std::pair{l, lr}, std::pair{r, rr}}) {
        auto holder = std::make_shared<cv::Mat>(image);
        frame->data = std::shared_ptr<const std::uint8_t>(holder, holder->data);
        frame->width = holder->cols;
        frame->height = holder->rows;
        frame->stride = holder->step;
      }
    }
  }

  DeviceInfo info_;
  Side sides_[2];
  FrameAssembler assembler_;
  std::unique_ptr<StereoRectifier> rectifier_;
  double tolerance_ = 0, tolerance_used_ = 0;
  bool host_clock_ = false;
  std::mutex mutex_;
  std::atomic<bool> stop_{true};
  std::atomic<std::int64_t> unpaired_{0};
  bool streaming_ = false;
};

}  // namespace

Backend MakeStereoRigBackend() {
  Backend b;
  b.scheme = "stereo";
  b.detail = "two devices paired by timestamp";
  b.list = [] { return std::vector<DeviceInfo>{}; };
  b.open = [](const Uri& uri, const DeviceOptions& options) -> std::unique_ptr<Device> {
    return std::make_unique<StereoRig>(uri, options);
  };
  return b;
}

}  // namespace stereorig::devices
