#include "devices/color_convert.h"

#include "devices/yuv422_kernels.h"

namespace stereorig::devices {
namespace {

// BT.601 full range, 16.16 fixed point (what the PrimeSense and UVC sensors deliver): 1.402, 0.344136,
// 0.714136, 1.772.
constexpr Yuv422Coefficients kBt601Full{0, 65536, 91881, 22554, 46802, 116130};

}  // namespace

void UyvyToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
               std::size_t dst_stride) {
  Yuv422ToRgbRows(src, src_stride, width, 0, height, true, kBt601Full, dst, dst_stride);
}

void YuyvToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
               std::size_t dst_stride) {
  Yuv422ToRgbRows(src, src_stride, width, 0, height, false, kBt601Full, dst, dst_stride);
}

}  // namespace stereorig::devices
