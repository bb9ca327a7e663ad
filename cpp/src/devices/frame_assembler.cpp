#include "devices/frame_assembler.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "stereorig/core/error.h"

namespace stereorig::devices {

void FrameAssembler::Reset(const std::vector<StreamType>& streams, bool latest, std::size_t queue_size) {
  std::lock_guard<std::mutex> lock(mutex_);
  streams_ = streams;
  pending_.clear();
  queue_.clear();
  latest_ = latest;
  queue_size_ = std::max<std::size_t>(1, queue_size);
  running_ = true;
  finished_ = false;
  failure_.clear();
  stats_ = DeviceStats{};
}

void FrameAssembler::Push(Frame frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_ || !failure_.empty()) return;
    if (std::find(streams_.begin(), streams_.end(), frame.stream) == streams_.end()) return;
    auto [slot, fresh] = pending_.try_emplace(frame.stream);
    if (!fresh) ++stats_.unpaired;  // e.g. depth at 60 fps with colour at 30: every other depth frame
    slot->second = std::move(frame);
    if (pending_.size() < streams_.size()) return;
    FrameSet set;
    for (StreamType s : streams_) set.frames.push_back(std::move(pending_[s]));
    pending_.clear();
    EnqueueLocked(std::move(set));
  }
  ready_.notify_all();
}

void FrameAssembler::PushSet(FrameSet set) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_ || !failure_.empty()) return;
    EnqueueLocked(std::move(set));
  }
  ready_.notify_all();
}

void FrameAssembler::EnqueueLocked(FrameSet set) {
  set.index = stats_.frame_sets++;
  if (latest_) {
    stats_.skipped += static_cast<std::int64_t>(queue_.size());
    queue_.clear();
  } else if (queue_.size() >= queue_size_) {
    queue_.pop_front();
    ++stats_.dropped;
  }
  queue_.push_back(std::move(set));
}

void FrameAssembler::Fail(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure_.empty()) failure_ = reason;
  }
  ready_.notify_all();
}

void FrameAssembler::Finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
  }
  ready_.notify_all();
}

void FrameAssembler::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
    pending_.clear();
    queue_.clear();
  }
  ready_.notify_all();
}

std::optional<FrameSet> FrameAssembler::Pop(double timeout_s) {
  if (!(timeout_s >= 0) || std::isinf(timeout_s))
    throw InvalidArgument("timeout: expected a finite number of seconds >= 0, got " + std::to_string(timeout_s));
  std::unique_lock<std::mutex> lock(mutex_);
  // Clamped to 30 years: a larger wait overflowed the clock's 64-bit nanoseconds, and wait_until then never
  // woke for arriving frames.
  const auto wait = std::chrono::duration<double>(std::min(timeout_s, 1e9));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(wait);
  const auto done = [&] { return !queue_.empty() || !failure_.empty() || finished_ || !running_; };
  if (!ready_.wait_until(lock, deadline, done)) {
    char msg[96];
    std::snprintf(msg, sizeof msg, ": timeout after %g s waiting for a frame set", timeout_s);
    throw DeviceTimeout(uri_ + msg);
  }
  if (!queue_.empty()) {
    FrameSet set = std::move(queue_.front());
    queue_.pop_front();
    return set;
  }
  if (!failure_.empty()) throw DeviceError(uri_ + ": " + failure_);
  if (!running_) throw DeviceError(uri_ + ": not streaming (call start() first)");
  return std::nullopt;  // finished and drained
}

DeviceStats FrameAssembler::Stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace stereorig::devices
