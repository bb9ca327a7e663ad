#pragma once
// A stereorig::Device over one OpenNI2 device: a live camera (PS1080, the virtual camera, Debian's Dummy)
// or a .oni recording played back by Debian's OniFile driver.
//
// Every OpenNI2 call runs on the OpenNI2 thread (openni2_thread.h), which also pumps the frames of every
// started device into its FrameAssembler; Read blocks on the assembler. Pumping with oniWaitForAnyStream
// (rather than OpenNI2's new-frame callbacks) makes fast playback lossless: for speed <= 0 the player runs
// in OpenNI2's manual mode, where a frame is produced only when it is waited for, and the device offers its
// streams to the wait only while the assembler's queue has room.
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <OniCAPI.h>

#include "devices/frame_assembler.h"
#include "devices/openni2/openni2_runtime.h"
#include "devices/openni2/openni2_thread.h"
#include "stereorig/core/atomic_file.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices::openni2 {

struct Crop {
  int x = 0, y = 0, width = 0, height = 0;
};

struct OpenOptions {
  std::string oni_uri;       // what oniDeviceOpen gets; empty: the first device
  bool playback = false;     // oni_uri is a .oni file
  double speed = 1.0;        // playback: 1 = real time; <= 0 as fast as the reader takes frames
  bool loop = false;         // playback: start again at the end
  int start_frame = 0;       // playback: frames with an index below this are skipped (seeking by skipping)
  std::optional<Crop> crop;  // a window of every started stream, where the driver crops
};

class Openni2Device final : public Device, private DeviceEvents, private FrameSource {
 public:
  // Opens the device; throws DeviceError (missing device, driver failure) naming `uri`.
  Openni2Device(std::string uri, OpenOptions options);
  ~Openni2Device() override;

  const DeviceInfo& Info() const override { return info_; }
  void Start(const StartOptions& options) override;
  void Stop() override;
  bool IsStreaming() const override;
  std::map<StreamType, VideoMode> ActiveModes() const override;
  std::optional<FrameSet> Read(double timeout_s) override;
  DeviceStats Stats() const override { return assembler_.Stats(); }
  CameraModel Intrinsics(StreamType stream) const override;
  // "registration" and "sync" (read-only: what the driver reports), and the colour camera's
  // auto_exposure / auto_white_balance / exposure / gain where the driver has them.
  std::vector<ControlInfo> Controls() const override;
  double GetControl(const std::string& name) const override;
  void SetControl(const std::string& name, double value) override;
  void StartRecording(const std::string& path) override;
  void StopRecording() override;
  void Close() override;

 private:
  struct Stream {
    StreamType type = StreamType::kDepth;
    OniStreamHandle handle = nullptr;
    VideoMode mode;                // the default mode, then the one last selected by Start
    bool selected = false;         // part of the running Start
    bool started = false;          // started in OpenNI2 (false during StopRecording's pause)
    bool software_mirror = false;  // the driver cannot mirror: flip rows while converting (a copy)
  };

  // DeviceEvents, called on driver threads.
  void Disconnected() override;
  void ErrorState(int state) override;
  void EndOfFile() override;

  void Open();
  void StartOnThread(const StartOptions& options);
  void CreateStreams();
  Stream* Find(StreamType type);
  const Stream* Find(StreamType type) const;
  void StartStreamsLocked();
  void StopStreamsLocked();
  void ApplyRegistrationLocked();
  void DestroyRecorderLocked();
  void RaiseRecordingErrorLocked();
  // FrameSource, on the OpenNI2 thread.
  void Streams(std::vector<OniStreamHandle>* out) override;
  void OnFrame(std::size_t index, OniFrame* frame) override;
  void OnRound() override;
  void OnError(OniStatus status) override;
  void Abandon() override;

  void StopLocked();
  void SettlePlayerLocked();  // see the .cpp: Debian's OniFile races stream destruction
  Frame MakeFrame(OniFrame* frame, const Stream& stream);
  [[noreturn]] void Fail(const std::string& what, OniStatus status) const;

  const std::string uri_;
  const OpenOptions options_;
  std::shared_ptr<Runtime> runtime_;
  OniDeviceHandle device_ = nullptr;
  std::string oni_uri_;  // the device's own URI, as OpenNI2 reports it in events
  DeviceInfo info_;
  bool dummy_quirks_ = false;  // Debian's DummyDevice: its stream threads are neither joined nor synchronized

  mutable std::mutex control_;  // Start / Stop / recording / Close
  std::vector<Stream> streams_;
  StartOptions start_options_;
  bool streaming_ = false;
  bool closed_ = false;
  std::chrono::steady_clock::time_point started_at_;
  OniRecorderHandle recorder_ = nullptr;
  // The .oni being recorded is a temporary beside the target, renamed over it once the recorder has finished
  // it: an existing file stays as it was until then, and a failed recording never replaces it.
  std::unique_ptr<AtomicFile> recording_file_;
  std::string recording_error_;  // a failed rename, raised by the next Stop / StopRecording / Close
  FrameAssembler assembler_;

  // The pump's state: only touched on the OpenNI2 thread.
  std::vector<Stream> pump_streams_;  // the selected streams, as Start left them
  std::vector<OniStreamHandle> pump_handles_;
  bool pumping_ = false;
  bool manual_ = false;     // fast playback: OpenNI2's manual mode, one frame per wait
  bool skipping_ = false;   // playback before start_frame
  bool pump_done_ = false;  // finished or failed: no more waiting
  std::map<StreamType, int> last_index_;
  std::map<StreamType, bool> reached_;

  std::atomic<bool> end_of_file_{false};
  std::atomic<bool> unplugged_{false};
  std::atomic<std::int64_t> sets_read_{0};  // for the flow control of fast playback
};

}  // namespace stereorig::devices::openni2
