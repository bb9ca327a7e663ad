#include "devices/openni2/openni2_thread.h"

#include <algorithm>

namespace stereorig::devices::openni2 {
namespace {

// How long one oniWaitForAnyStream may keep the thread from running queued calls.
constexpr int kWaitSliceMs = 10;

std::atomic<OniThread*> g_instance{nullptr};

// Destroyed at exit after main() (and after Python's finalization), but before the static destructors of
// libOpenNI2, which was loaded (and constructed) before libstereorig.
struct ExitGuard {
  ~ExitGuard() {
    if (OniThread* t = g_instance.load()) t->Retire();
  }
} exit_guard;

}  // namespace

OniThread& OniThread::Get() {
  // Never destroyed: the thread must outlive every OpenNI2 call, including frame releases during exit.
  static OniThread* instance = [] {
    auto* t = new OniThread();
    g_instance = t;
    return t;
  }();
  return *instance;
}

OniThread::OniThread() {
  std::thread t([this] { Run(); });
  id_ = t.get_id();
  t.detach();
}

void OniThread::Post(std::function<void()> f) {
  if (exiting_) return;  // dropping `f` releases what it holds; nothing calls OpenNI2 any more
  if (OnThread()) {
    f();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back(std::move(f));
  }
  wake_.notify_one();
}

void OniThread::Wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    woken_ = true;
  }
  wake_.notify_one();
}

void OniThread::Retire() {
  if (exiting_ || OnThread()) return;
  try {
    Call([this] {  // after everything queued before it
      const std::vector<FrameSource*> left = sources_;
      for (FrameSource* s : left) s->Abandon();
      sources_.clear();
      exiting_ = true;
    });
  } catch (...) {
  }
}

void OniThread::AddSource(FrameSource* source) {
  if (std::find(sources_.begin(), sources_.end(), source) == sources_.end()) sources_.push_back(source);
}

void OniThread::RemoveSource(FrameSource* source) {
  sources_.erase(std::remove(sources_.begin(), sources_.end(), source), sources_.end());
}

void OniThread::RunTasks() {
  std::deque<std::function<void()>> tasks;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks.swap(tasks_);
    woken_ = false;
  }
  for (std::function<void()>& task : tasks) {
    if (exiting_) return;  // retired meanwhile: the rest is dropped
    try {
      task();  // Call's tasks carry their own exceptions to the caller
    } catch (...) {
    }
  }
}

void OniThread::Run() {
  std::vector<OniStreamHandle> all, own;
  std::vector<std::pair<FrameSource*, std::size_t>> owner;
  std::vector<FrameSource*> round;
  for (;;) {
    RunTasks();
    if (exiting_) {  // retired: park for good, the process is ending
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [] { return false; });
    }
    round = sources_;
    for (FrameSource* s : round) s->OnRound();
    all.clear();
    owner.clear();
    for (FrameSource* s : sources_) {
      own.clear();
      s->Streams(&own);
      for (std::size_t i = 0; i < own.size(); ++i) {
        all.push_back(own[i]);
        owner.emplace_back(s, i);
      }
    }
    if (all.empty()) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return !tasks_.empty() || woken_; });
      woken_ = false;
      continue;
    }
    int index = -1;
    const OniStatus rc = oniWaitForAnyStream(all.data(), static_cast<int>(all.size()), &index, kWaitSliceMs);
    if (rc == ONI_STATUS_OK && index >= 0 && static_cast<std::size_t>(index) < all.size()) {
      OniFrame* frame = nullptr;
      const OniStatus read = oniStreamReadFrame(all[index], &frame);
      if (read == ONI_STATUS_OK && frame != nullptr)
        owner[index].first->OnFrame(owner[index].second, frame);
      else
        owner[index].first->OnError(read == ONI_STATUS_OK ? ONI_STATUS_ERROR : read);
    } else if (rc != ONI_STATUS_TIME_OUT) {
      round.clear();
      for (const auto& [s, i] : owner)
        if (std::find(round.begin(), round.end(), s) == round.end()) round.push_back(s);
      for (FrameSource* s : round) s->OnError(rc);
    }
  }
}

}  // namespace stereorig::devices::openni2
