#pragma once
// A Kinect v1 opened through libfreenect's asynchronous API (or fakenect's replay of a dump folder).
//
// One freenect context per device; while streaming, an event thread runs freenect_process_events, whose
// callbacks hand frames to the FrameAssembler. libfreenect writes each frame into a buffer of ours
// (freenect_set_depth_buffer / freenect_set_video_buffer); the callback wraps that buffer into the Frame and
// registers the next one from a pool, so frames are never copied, except depth_1mm computed from raw codes
// (a conversion into a new buffer).
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <libfreenect.h>

#include "devices/frame_assembler.h"
#include "devices/freenect/buffer_pool.h"
#include "devices/freenect/depth_conversion.h"
#include "devices/freenect/device_clock.h"
#include "devices/freenect/freenect_library.h"
#include "devices/freenect/freenect_modes.h"
#include "devices/uri.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices::freenect {

class FreenectDevice final : public Device {
 public:
  // Opens freenect://<index> (empty: 0) or freenect://<camera serial>. Options: depth_format=depth_1mm|
  // depth_raw11 (the depth stream's default mode). Throws DeviceError when there is no such Kinect.
  FreenectDevice(const Uri& uri, const DeviceOptions& options);
  ~FreenectDevice() override;

  const DeviceInfo& Info() const override { return info_; }
  void Start(const StartOptions& options) override;
  void Stop() override;
  bool IsStreaming() const override;
  std::map<StreamType, VideoMode> ActiveModes() const override;
  std::optional<FrameSet> Read(double timeout_s) override;
  DeviceStats Stats() const override { return assembler_.Stats(); }
  CameraModel Intrinsics(StreamType stream) const override;

  std::vector<ControlInfo> Controls() const override;
  double GetControl(const std::string& name) const override;
  void SetControl(const std::string& name, double value) override;

  void Close() override;

 private:
  struct ActiveStream {
    bool on = false;
    NativeMode mode;
    std::shared_ptr<BufferPool> pool;
    BufferPool::Buffer buffer;  // the one libfreenect writes into now
    std::int64_t count = 0;
  };

  static void OnDepth(freenect_device* dev, void* data, std::uint32_t timestamp);
  static void OnVideo(freenect_device* dev, void* data, std::uint32_t timestamp);
  void Deliver(ActiveStream& stream, bool depth, void* data, std::uint32_t timestamp);
  void EventLoop();
  void StopLocked();
  void CloseLocked();
  freenect_raw_tilt_state TiltState() const;
  const NativeMode& FindNative(StreamType stream, const VideoMode& mode) const;

  const Library& lib_;
  std::string uri_;  // canonical freenect://<index or serial>, in every message
  DeviceInfo info_;
  std::vector<NativeMode> modes_;
  double depth_focal_ = kNominalDepthFocal;
  RawToMmTable mm_table_;

  bool by_serial_ = false;
  int index_ = 0;
  freenect_context* ctx_ = nullptr;
  freenect_device* dev_ = nullptr;
  bool owns_fakenect_ = false;

  mutable std::mutex state_mutex_;  // Start / Stop / Close
  bool streaming_ = false;
  bool registered_ = false;
  ActiveStream depth_;
  ActiveStream video_;  // colour or IR: libfreenect has one video stream
  DeviceClock clock_;
  FrameAssembler assembler_;
  std::thread events_;
  std::atomic<bool> stop_events_{false};

  mutable std::mutex control_mutex_;
  freenect_raw_tilt_state fake_tilt_{};  // fakenect: copied by the event thread after each event
  double led_ = std::nan("");            // libfreenect cannot read the LED back
};

}  // namespace stereorig::devices::freenect
