// DetectMany(): Detect() over a list of images on a small pool of std::threads. Each image's failure
// (no board, unsupported image) becomes that image's found = false and message, never an exception.
#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>

#include "detect_internal.h"
#include "stereorig/calib/detect.h"
#include "stereorig/core/error.h"

namespace stereorig {

std::vector<Detection> DetectMany(const std::vector<cv::Mat>& images, const Target& target,
                                  const DetectOptions& options, int threads) {
  target.Validate();  // a bad target or options are the caller's error, not one per image
  calib_internal::ValidateOptions(options);
  Require(threads >= 0, "threads", ">= 0 (0: one per hardware thread)");
  std::vector<Detection> out(images.size());
  int workers = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::max(1, std::min<int>(workers, static_cast<int>(images.size())));
  std::atomic<size_t> next{0};
  auto work = [&]() {
    for (size_t k = next++; k < images.size(); k = next++) {
      try {
        out[k] = Detect(images[k], target, options);
      } catch (const std::exception& e) {
        out[k] = Detection{};
        out[k].message = std::string("image ") + std::to_string(k) + ": " + e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return out;
}

}  // namespace stereorig
