#pragma once
// One stream (depth, colour or IR) of the stereorig virtual camera: its video mode, cropping, mirroring and
// field-of-view properties, and a thread that renders the analytic scene (scene.h) at the mode's frame rate.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "virtual_camera/oni_driver.h"

namespace stereorig::vcam {

// What a stream needs from its device: the shared clock (frame k is due at origin + k * period, so streams
// of one rate carry the same indices and timestamps: they are frame-synchronized by construction), and a
// hook called before each frame that returns false once the device is "unplugged".
struct DeviceClock {
  std::chrono::steady_clock::time_point origin;
  std::function<bool()> may_deliver;
};

class VcamStream : public oni::driver::StreamBase {
 public:
  VcamStream(OniSensorType type, const std::vector<OniVideoMode>& modes, const DeviceClock* clock);
  ~VcamStream() override;

  OniStatus setProperty(int id, const void* data, int size) override;
  OniStatus getProperty(int id, void* data, int* size) override;
  OniBool isPropertySupported(int id) override;
  int getRequiredFrameSize() override;
  OniStatus start() override;
  void stop() override;

 private:
  void Run();
  void Render(OniFrame* frame, std::int64_t index);

  const OniSensorType type_;
  const std::vector<OniVideoMode> modes_;
  const DeviceClock* clock_;

  std::mutex mutex_;  // guards the settings below and the thread state
  OniVideoMode mode_;
  OniCropping cropping_{};
  bool mirror_ = false;
  float hfov_;
  float vfov_;
  // Colour camera settings: stored and reported, the scene's colours do not depend on them.
  OniBool auto_exposure_ = TRUE;
  OniBool auto_white_balance_ = TRUE;
  int exposure_ = 100;
  int gain_ = 100;

  std::condition_variable wake_;
  bool running_ = false;
  std::thread thread_;
};

}  // namespace stereorig::vcam
