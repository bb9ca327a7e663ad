#pragma once
// Thread-safe hand-over from driver threads to Device::Read, shared by the backends.
// Driver callbacks Push() frames; a frame set is complete when every started stream has delivered a frame
// since the last set (a stream that delivers twice first keeps only its newest frame). Complete sets go into
// a bounded queue (or, in latest mode, replace the waiting one). Pop() waits with a timeout and turns a
// recorded failure (unplugged device) or a timeout into DeviceError.
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "stereorig/devices/device.h"

namespace stereorig::devices {

class FrameAssembler {
 public:
  // `uri` names the device in error messages.
  explicit FrameAssembler(std::string uri) : uri_(std::move(uri)) {}

  // Forgets everything and expects frames of `streams`; called by Start.
  void Reset(const std::vector<StreamType>& streams, bool latest, std::size_t queue_size);
  // From any thread. Frames of streams not started are ignored.
  void Push(Frame frame);
  // A set assembled elsewhere (a stereo rig's pair); it gets the next set index.
  void PushSet(FrameSet set);
  // The device failed (unplugged, driver error): waiting and later Pops throw DeviceError(reason).
  void Fail(const std::string& reason);
  // End of a recording: once the queue is empty, Pop returns nullopt.
  void Finish();
  // Wakes a waiting Pop after Stop: it throws DeviceError("... not streaming"). A timeout throws DeviceTimeout.
  void Stop();

  std::optional<FrameSet> Pop(double timeout_s);
  DeviceStats Stats() const;

 private:
  // Numbers `set` and queues it under the read policy (mutex_ held).
  void EnqueueLocked(FrameSet set);

  std::string uri_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<StreamType> streams_;
  std::map<StreamType, Frame> pending_;
  std::deque<FrameSet> queue_;
  bool latest_ = false;
  std::size_t queue_size_ = 16;
  bool running_ = false;
  bool finished_ = false;
  std::string failure_;
  DeviceStats stats_;
};

}  // namespace stereorig::devices
