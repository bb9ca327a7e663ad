#pragma once
// Owned frame buffers that libfreenect writes into (freenect_set_depth_buffer / freenect_set_video_buffer),
// so a delivered Frame can keep its buffer while the next frame goes into another one: zero-copy.
//
// Take() hands out a free buffer (or a new one); Share() turns a filled buffer into the Frame's shared
// pointer, whose deleter gives the buffer back when the last Frame (or numpy array) lets go. Buffers given
// back after the pool is destroyed are simply freed.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace stereorig::devices::freenect {

class BufferPool : public std::enable_shared_from_this<BufferPool> {
 public:
  using Buffer = std::unique_ptr<std::uint8_t[]>;
  static std::shared_ptr<BufferPool> Create(std::size_t bytes);

  std::size_t bytes() const { return bytes_; }
  Buffer Take();
  std::shared_ptr<const std::uint8_t> Share(Buffer buffer);
  std::size_t allocated() const;  // buffers created so far (tests: reuse keeps this small)

 private:
  explicit BufferPool(std::size_t bytes) : bytes_(bytes) {}
  void GiveBack(std::uint8_t* buffer);

  const std::size_t bytes_;
  mutable std::mutex mutex_;
  std::vector<Buffer> free_;
  std::size_t allocated_ = 0;
};

}  // namespace stereorig::devices::freenect
