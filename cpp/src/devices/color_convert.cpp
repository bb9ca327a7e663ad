#include "devices/color_convert.h"

#include <algorithm>

namespace stereorig::devices {
namespace {

// BT.601 full range, 16.16 fixed point (what the PrimeSense and UVC sensors deliver).
inline std::uint8_t Clamp(int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); }

inline void YuvPixel(int y, int u, int v, std::uint8_t* rgb) {
  const int d = u - 128, e = v - 128;
  const int c = y << 16;
  rgb[0] = Clamp((c + 91881 * e + 32768) >> 16);
  rgb[1] = Clamp((c - 22554 * d - 46802 * e + 32768) >> 16);
  rgb[2] = Clamp((c + 116130 * d + 32768) >> 16);
}

// One 4:2:2 layout: byte offsets of Y0, U, Y1, V within each 4-byte macropixel.
template <int kY0, int kU, int kY1, int kV>
void Convert(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
             std::size_t dst_stride) {
  for (int r = 0; r < height; ++r) {
    const std::uint8_t* s = src + static_cast<std::size_t>(r) * src_stride;
    std::uint8_t* d = dst + static_cast<std::size_t>(r) * dst_stride;
    for (int x = 0; x + 1 < width; x += 2, s += 4, d += 6) {
      YuvPixel(s[kY0], s[kU], s[kV], d);
      YuvPixel(s[kY1], s[kU], s[kV], d + 3);
    }
  }
}

}  // namespace

void UyvyToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
               std::size_t dst_stride) {
  Convert<1, 0, 3, 2>(src, src_stride, width, height, dst, dst_stride);
}

void YuyvToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
               std::size_t dst_stride) {
  Convert<0, 1, 2, 3>(src, src_stride, width, height, dst, dst_stride);
}

}  // namespace stereorig::devices
