#pragma once
// One V4L2 video-capture node (/dev/videoN): format and frame-rate negotiation with read-back, mmap streaming
// on a capture thread that sleeps in poll(), kernel timestamps, decoding to RGB888 / grey, and the driver's
// controls. See README.md in this folder for the URI, options and conventions.
#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "devices/frame_assembler.h"
#include "devices/uri.h"
#include "devices/v4l2/v4l2_controls.h"
#include "devices/v4l2/v4l2_decode.h"
#include "devices/v4l2/v4l2_enumerate.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices::v4l2 {

class V4l2Device final : public Device {
 public:
  // Opens v4l2:///dev/videoN (or v4l2://N, or v4l2:// for the first capture node). Options: width, height,
  // fps, format (the default mode request), buffers (2..32, default 4), raw, yuv_range, calibration, input
  // (VIDIOC_S_INPUT index), standard (NTSC, PAL, ...: analogue inputs).
  V4l2Device(const Uri& uri, const DeviceOptions& options);
  ~V4l2Device() override;

  const DeviceInfo& Info() const override { return info_; }
  void Start(const StartOptions& options) override;
  void Stop() override;
  bool IsStreaming() const override;
  std::map<StreamType, VideoMode> ActiveModes() const override;
  std::optional<FrameSet> Read(double timeout_s) override { return assembler_.Pop(timeout_s); }
  DeviceStats Stats() const override { return assembler_.Stats(); }
  CameraModel Intrinsics(StreamType stream) const override;

  std::vector<ControlInfo> Controls() const override;
  double GetControl(const std::string& name) const override;
  void SetControl(const std::string& name, double value) override;

  void Close() override;

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };

  const NativeMode& Choose(const ModeRequest& request) const;
  void Configure(const NativeMode& native);
  void AllocateBuffers();
  void ReleaseBuffers();
  void CaptureLoop();
  void StopLocked();
  void CloseLocked();
  Control FindControl(const std::string& name) const;  // with state_mutex_ held

  std::string uri_;  // v4l2:///dev/videoN, in every message
  std::string path_;
  DeviceInfo info_;
  Capabilities caps_;
  std::vector<NativeMode> modes_;      // the listed ones (DeviceInfo)
  std::vector<NativeMode> all_modes_;  // also the unlisted BGR24 twins of RGB24 modes, for format=BGR3
  ModeRequest base_request_;           // from the width / height / fps / format options
  std::optional<NativeFormat> format_option_;
  int buffer_count_ = 4;
  bool keep_raw_ = false;
  std::string yuv_range_ = "auto";
  std::optional<CameraModel> calibration_;
  std::string calibration_path_;

  mutable std::mutex state_mutex_;  // Start / Stop / Close / controls
  int fd_ = -1;
  int wake_fd_ = -1;  // eventfd: Stop wakes the capture thread out of poll()
  bool streaming_ = false;
  std::vector<Buffer> buffers_;
  NativeMode active_native_;
  VideoMode active_mode_;  // what the driver applied
  std::size_t stride_ = 0;
  YuvSpec yuv_;
  bool kernel_timestamps_ = true;
  std::thread capture_;
  std::atomic<std::int64_t> bad_frames_{0};  // V4L2_BUF_FLAG_ERROR, short or undecodable frames (skipped)
  FrameAssembler assembler_;
};

}  // namespace stereorig::devices::v4l2
