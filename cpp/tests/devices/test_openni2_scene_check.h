#pragma once
// Checks frames of the stereorig virtual camera against the analytic scene (virtual_camera/scene.h),
// pixel by pixel, computing every expected value from the scene functions directly.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "stereorig/devices/device.h"
#include "virtual_camera/scene.h"

namespace stereorig::test {

// Which window of the full w x h image a frame shows, and whether it is mirrored (scene.h's pixel (u, v)
// appears at frame pixel (x, y) with u = mirror ? w - 1 - (ox + x) : ox + x, v = oy + y).
struct Window {
  int full_width = 0, full_height = 0;
  int ox = 0, oy = 0;
  bool mirror = false;
};

inline Window Full(int w, int h, bool mirror = false) { return Window{w, h, 0, 0, mirror}; }

// Largest |channel difference| between UYVY -> RGB and the scene colour that the tests accept: the virtual
// camera rounds RGB to 8-bit YUV (BT.601 full range) and the backend rounds back, each within half a step
// of 1.772 (blue) -> at most 2.
constexpr int kYuvTolerance = 2;

// Returns "" when every pixel of `f` equals the scene at frame `index` (colour from YUV within
// kYuvTolerance), else a description of the first mismatch and the count (just the first with
// `first_only`, for searching which index a frame shows).
inline std::string CompareWithScene(const Frame& f, const Window& win, std::int64_t index, PixelFormat mode_format,
                                    bool first_only = false) {
  const vcam::View view{win.full_width, win.full_height, vcam::kDefaultHfov, vcam::kDefaultVfov};
  long bad = 0;
  std::string first;
  for (int y = 0; y < f.height; ++y) {
    const std::uint8_t* row = f.data.get() + static_cast<std::size_t>(y) * f.stride;
    const int v = win.oy + y;
    for (int x = 0; x < f.width; ++x) {
      const int u = win.mirror ? win.full_width - 1 - (win.ox + x) : win.ox + x;
      long got = 0, want = 0;
      int tolerance = 0;
      bool ok = true;
      switch (mode_format) {
        case PixelFormat::kDepth1mm:
          got = reinterpret_cast<const std::uint16_t*>(row)[x];
          want = vcam::Depth1mm(view, u, v, index);
          ok = got == want;
          break;
        case PixelFormat::kDepth100um:
          got = reinterpret_cast<const std::uint16_t*>(row)[x];
          want = vcam::Depth100um(view, u, v, index);
          ok = got == want;
          break;
        case PixelFormat::kGray16:
          got = reinterpret_cast<const std::uint16_t*>(row)[x];
          want = vcam::Ir(view, u, v, index);
          ok = got == want;
          break;
        case PixelFormat::kRgb888:
        case PixelFormat::kYuv422: {
          tolerance = mode_format == PixelFormat::kYuv422 ? kYuvTolerance : 0;
          const vcam::Rgb c = vcam::Color(view, u, v, index);
          const std::uint8_t* p = row + 3 * x;
          const int d[3] = {p[0] - c.r, p[1] - c.g, p[2] - c.b};
          for (int k = 0; k < 3; ++k) {
            if (std::abs(d[k]) > tolerance) {
              ok = false;
              got = p[k];
              want = k == 0 ? c.r : (k == 1 ? c.g : c.b);
            }
          }
          break;
        }
        default: return "unexpected format";
      }
      if (!ok && bad++ == 0)
        first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") = " + std::to_string(got) +
                ", scene says " + std::to_string(want) + (tolerance ? " (+-" + std::to_string(tolerance) + ")" : "");
      if (!ok && first_only) return first;
    }
  }
  if (bad == 0) return "";
  return std::to_string(bad) + " pixels differ from the scene at index " + std::to_string(index) + "; first: " + first;
}

}  // namespace stereorig::test
