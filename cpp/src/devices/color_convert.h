#pragma once
// Pixel conversions the backends share: 4:2:2 YUV to RGB (BT.601, full range as the sensors deliver it).
#include <cstddef>
#include <cstdint>

namespace stereorig::devices {

// UYVY (OpenNI2's YUV422) and YUYV rows of `width` pixels to RGB888. `width` must be even.
void UyvyToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
               std::size_t dst_stride);
void YuyvToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* dst,
               std::size_t dst_stride);

}  // namespace stereorig::devices
