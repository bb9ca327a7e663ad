#pragma once
// OpenNI2's process-global state, reference-counted: oniInitialize when the first user appears, oniShutdown
// when the last one (a device, a list() call, a frame still referenced by numpy) goes away. Also routes
// OpenNI2's device events (disconnect, error, end of file) to the open devices that care.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <OniCAPI.h>

namespace stereorig::devices::openni2 {

// Receives device events on an OpenNI2 driver thread. Implementations must only record the event (no
// OpenNI2 calls, no waiting): the driver may hold its own locks while it reports.
class DeviceEvents {
 public:
  virtual ~DeviceEvents() = default;
  virtual void Disconnected() = 0;
  virtual void ErrorState(int state) = 0;
  virtual void EndOfFile() = 0;
};

class Runtime {
 public:
  // The shared runtime, initializing OpenNI2 if needed; throws DeviceError naming `who` if it cannot.
  static std::shared_ptr<Runtime> Acquire(const std::string& who);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Events of the device whose OpenNI2 URI is `oni_uri` go to `sink` until Unwatch(sink) returns.
  void Watch(const std::string& oni_uri, DeviceEvents* sink);
  void Unwatch(DeviceEvents* sink);

 private:
  Runtime() = default;
  static void ONI_CALLBACK_TYPE OnConnected(const OniDeviceInfo*, void*) {}
  static void ONI_CALLBACK_TYPE OnDisconnected(const OniDeviceInfo* info, void* cookie);
  static void ONI_CALLBACK_TYPE OnStateChanged(const OniDeviceInfo* info, OniDeviceState state, void* cookie);

  OniCallbackHandle callbacks_ = nullptr;
  std::mutex watch_mutex_;
  std::vector<std::pair<std::string, DeviceEvents*>> watchers_;
};

// "<what>: <OpenNI2's extended error>" (or the status code when OpenNI2 says nothing).
std::string OniError(OniStatus status);

}  // namespace stereorig::devices::openni2
