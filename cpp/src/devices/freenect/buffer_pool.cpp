#include "devices/freenect/buffer_pool.h"

namespace stereorig::devices::freenect {

namespace {
// More idle buffers than this are freed rather than kept: a consumer that held many frames at once should
// not pin that memory forever.
constexpr std::size_t kMaxIdle = 8;
}  // namespace

std::shared_ptr<BufferPool> BufferPool::Create(std::size_t bytes) {
  return std::shared_ptr<BufferPool>(new BufferPool(bytes));
}

BufferPool::Buffer BufferPool::Take() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!free_.empty()) {
      Buffer b = std::move(free_.back());
      free_.pop_back();
      return b;
    }
    ++allocated_;
  }
  return Buffer(new std::uint8_t[bytes_]);
}

std::shared_ptr<const std::uint8_t> BufferPool::Share(Buffer buffer) {
  std::weak_ptr<BufferPool> pool = weak_from_this();
  return std::shared_ptr<const std::uint8_t>(buffer.release(), [pool](const std::uint8_t* p) {
    auto* raw = const_cast<std::uint8_t*>(p);
    if (auto alive = pool.lock()) {
      alive->GiveBack(raw);
    } else {
      delete[] raw;
    }
  });
}

std::size_t BufferPool::allocated() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return allocated_;
}

void BufferPool::GiveBack(std::uint8_t* buffer) {
  Buffer b(buffer);
  std::lock_guard<std::mutex> lock(mutex_);
  if (free_.size() < kMaxIdle) free_.push_back(std::move(b));
}

}  // namespace stereorig::devices::freenect
