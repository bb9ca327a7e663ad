#pragma once
// 4:2:2 Y'CbCr (YUYV, UYVY) to RGB888 with SIMD (Highway, dispatched at run time). The arithmetic is the
// integer 16.16 fixed point of the scalar definition below on every target, so every CPU gives the same
// bytes: for each pixel, with U, V the pair's chroma,
//   R = clamp((y_scale * (Y - y_offset) + 32768 + rv * (V - 128)) >> 16)
//   G = clamp((y_scale * (Y - y_offset) + 32768 - gu * (U - 128) - gv * (V - 128)) >> 16)
//   B = clamp((y_scale * (Y - y_offset) + 32768 + bu * (U - 128)) >> 16)
// (>> is an arithmetic shift, clamp to [0, 255]).
#include <cstddef>
#include <cstdint>

namespace stereorig::devices {

struct Yuv422Coefficients {
  int y_offset;  // 16 for limited range, 0 for full range
  int y_scale;   // 16.16 fixed point
  int rv, gu, gv, bu;
};

// Rows [row_begin, row_end) of a width x height image; `width` even.
void Yuv422ToRgbRows(const std::uint8_t* src, std::size_t src_stride, int width, int row_begin, int row_end, bool uyvy,
                     const Yuv422Coefficients& k, std::uint8_t* dst, std::size_t dst_stride);

}  // namespace stereorig::devices
