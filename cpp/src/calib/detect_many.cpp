// DetectMany(): Detect() over a list of images on the library's ParallelFor. Each image's failure
// (no board, unsupported image) becomes that image's found = false and message, never an exception.
#include <exception>
#include <string>

#include "detect_internal.h"
#include "stereorig/calib/detect.h"
#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"

namespace stereorig {

std::vector<Detection> DetectMany(const std::vector<cv::Mat>& images, const Target& target,
                                  const DetectOptions& options, int threads) {
  target.Validate();  // a bad target or options are the caller's error, not one per image
  calib_internal::ValidateOptions(options);
  Require(threads >= 0, "threads", ">= 0 (0: one per hardware thread)");
  std::vector<Detection> out(images.size());
  ParallelFor(static_cast<int>(images.size()), threads, [&](int k) {
    try {
      out[static_cast<std::size_t>(k)] = Detect(images[static_cast<std::size_t>(k)], target, options);
    } catch (const std::exception& e) {
      out[static_cast<std::size_t>(k)] = Detection{};
      out[static_cast<std::size_t>(k)].message = "image " + std::to_string(k) + ": " + e.what();
    }
  });
  return out;
}

}  // namespace stereorig
