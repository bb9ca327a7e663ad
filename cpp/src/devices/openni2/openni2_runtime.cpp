#include "devices/openni2/openni2_runtime.h"

#include <algorithm>

#include "devices/openni2/openni2_thread.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::openni2 {
namespace {

// Guards the current runtime. Initialization and shutdown themselves run on the OpenNI2 thread, one after
// the other, and OpenNI2 counts oniInitialize/oniShutdown pairs, so a new runtime acquired while the old one
// shuts down stays correct: the counter goes 1 -> 2 -> 1, or 1 -> 0 -> 1.
std::mutex& GlobalMutex() {
  static std::mutex m;
  return m;
}
std::weak_ptr<Runtime>& Current() {
  static std::weak_ptr<Runtime> current;
  return current;
}

}  // namespace

std::string OniError(OniStatus status) {
  const char* extended = oniGetExtendedError();
  // OpenNI2's text is tab-indented lines: one line, "; " between them, for a one-line error.
  std::string text;
  bool gap = false;
  for (const char* c = extended ? extended : ""; *c; ++c) {
    const bool space = *c == '\n' || *c == '\t' || *c == '\r' || *c == ' ';
    if (space) {
      gap = gap || *c == '\n';
      if (!text.empty() && text.back() != ' ') text += ' ';
      continue;
    }
    if (gap && !text.empty()) text.back() == ' ' ? text.replace(text.size() - 1, 1, "; ") : text += "; ";
    gap = false;
    text += *c;
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  if (text.empty()) text = "OpenNI2 status " + std::to_string(static_cast<int>(status));
  return text;
}

// Why shut down at all (instead of keeping OpenNI2 initialized until exit): oniShutdown unloads the drivers,
// so a process can re-scan after a device was plugged in, and nothing OpenNI2 runs during static
// destruction at exit (where Debian's drivers' threads have crashed). The one driver that crashes at
// shutdown, Debian's DummyDevice, does so only while its stream threads are alive; Openni2Device::Stop
// waits them out before a stream can be destroyed, so shutting down is safe.
std::shared_ptr<Runtime> Runtime::Acquire(const std::string& who) {
  std::lock_guard<std::mutex> lock(GlobalMutex());  // never taken on the OpenNI2 thread: no deadlock
  if (std::shared_ptr<Runtime> existing = Current().lock()) return existing;
  std::shared_ptr<Runtime> runtime = OniThread::Get().Call([&] {
    const OniStatus rc = oniInitialize(ONI_API_VERSION);
    if (rc != ONI_STATUS_OK) {
      const std::string why = OniError(rc);
      oniShutdown();  // balances OpenNI2's initialization counter, which counts failed attempts too
      throw DeviceError(who + ": OpenNI2 failed to initialize (" + why +
                        "); it loads its drivers from OpenNI2/Drivers next to libOpenNI2.so.0");
    }
    std::shared_ptr<Runtime> r(new Runtime());
    OniDeviceCallbacks callbacks{&Runtime::OnConnected, &Runtime::OnDisconnected, &Runtime::OnStateChanged};
    oniRegisterDeviceCallbacks(&callbacks, r.get(), &r->callbacks_);
    return r;
  });
  Current() = runtime;
  return runtime;
}

Runtime::~Runtime() {
  if (OniThread::Get().Exiting()) return;  // the process ends: leave OpenNI2 to its own destructors
  OniThread::Get().Call([this] {
    if (callbacks_ != nullptr) oniUnregisterDeviceCallbacks(callbacks_);
    oniShutdown();
  });
}

void Runtime::Watch(const std::string& oni_uri, DeviceEvents* sink) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  watchers_.emplace_back(oni_uri, sink);
}

void Runtime::Unwatch(DeviceEvents* sink) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  watchers_.erase(std::remove_if(watchers_.begin(), watchers_.end(), [&](const auto& w) { return w.second == sink; }),
                  watchers_.end());
}

void ONI_CALLBACK_TYPE Runtime::OnDisconnected(const OniDeviceInfo* info, void* cookie) {
  auto* self = static_cast<Runtime*>(cookie);
  std::lock_guard<std::mutex> lock(self->watch_mutex_);
  for (const auto& [uri, sink] : self->watchers_)
    if (info != nullptr && uri == info->uri) sink->Disconnected();
}

void ONI_CALLBACK_TYPE Runtime::OnStateChanged(const OniDeviceInfo* info, OniDeviceState state, void* cookie) {
  auto* self = static_cast<Runtime*>(cookie);
  std::lock_guard<std::mutex> lock(self->watch_mutex_);
  for (const auto& [uri, sink] : self->watchers_) {
    if (info == nullptr || uri != info->uri) continue;
    if (state == ONI_DEVICE_STATE_EOF)
      sink->EndOfFile();
    else if (state == ONI_DEVICE_STATE_ERROR)
      sink->ErrorState(static_cast<int>(state));
  }
}

}  // namespace stereorig::devices::openni2
