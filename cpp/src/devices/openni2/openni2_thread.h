#pragma once
// The one thread that calls OpenNI2.
//
// Why: Debian's libOpenNI2 keeps a per-thread error buffer for every thread that ever called its C API
// (every oni* function, oniFrameRelease included, clears it first) and, on each call, probes all of those
// threads with pthread_kill(tid, 0). Once such a thread has exited and its stack was unmapped, the probe
// dereferences freed memory and the process crashes (seen as a SIGSEGV in __pthread_kill_implementation
// under oniWaitForAnyStream). Python's and the user's threads come and go, so stereorig never calls
// OpenNI2 from them: everything runs here, on a thread that lives as long as the process.
//
// Besides running calls, the thread pumps frames: between calls it waits in oniWaitForAnyStream on the
// streams of every registered FrameSource and hands each frame to its source.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <future>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include <OniCAPI.h>

namespace stereorig::devices::openni2 {

// A started device, as the thread sees it. All methods run on the OpenNI2 thread.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The streams to wait on now; empty while the source wants no frames (paused, queue full, failed).
  virtual void Streams(std::vector<OniStreamHandle>* out) = 0;
  // A frame of Streams()[index] (the reference is the source's to release).
  virtual void OnFrame(std::size_t index, OniFrame* frame) = 0;
  // Called once per round; the source may poll its own state (end of a recording).
  virtual void OnRound() = 0;
  // OpenNI2 failed while waiting on or reading this source's streams.
  virtual void OnError(OniStatus status) = 0;
  // The process exits with the device still started: stop its streams (and recording) for good.
  virtual void Abandon() = 0;
};

class OniThread {
 public:
  static OniThread& Get();

  // Runs `f` on the OpenNI2 thread and returns its result (or rethrows its exception). Called on the
  // OpenNI2 thread itself, runs `f` inline.
  template <typename F>
  auto Call(F&& f) -> std::invoke_result_t<F&> {
    using R = std::invoke_result_t<F&>;
    if (exiting_) throw std::runtime_error("OpenNI2 is not available while the process exits");
    if (OnThread()) return f();
    std::packaged_task<R()> task(std::forward<F>(f));
    std::future<R> result = task.get_future();
    Post([&task] { task(); });
    return result.get();
  }
  // Queues `f` without waiting (frame releases); inline on the OpenNI2 thread.
  void Post(std::function<void()> f);
  // Wakes the thread so it re-asks the sources for their streams (a reader made room).
  void Wake();

  // At exit, before libOpenNI2's own static destructors: finishes the queued calls (frame releases, the
  // last oniShutdown), stops the streams of devices still started (no driver thread then runs into
  // OpenNI2's destroyed state), then OpenNI2 is never called again (later calls throw, posted work is
  // dropped).
  void Retire();
  bool Exiting() const { return exiting_; }

  // Only on the OpenNI2 thread (inside Call).
  void AddSource(FrameSource* source);
  void RemoveSource(FrameSource* source);
  bool OnThread() const { return std::this_thread::get_id() == id_; }

 private:
  OniThread();
  void Run();
  void RunTasks();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  bool woken_ = false;
  std::vector<FrameSource*> sources_;  // touched on the thread only
  std::thread::id id_;
  std::atomic<bool> exiting_{false};
};

}  // namespace stereorig::devices::openni2
