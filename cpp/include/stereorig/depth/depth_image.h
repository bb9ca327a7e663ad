#pragma once
// A borrowed depth image: uint16 millimetres (0 = no value, any scale through `metres_per_unit`) or float32
// metres (NaN, 0 or negative = no value). Depth is the Z coordinate in the camera frame (along the optical
// axis, as Kinect / OpenNI / RealSense deliver it), not the distance along the ray.
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace stereorig {

enum class DepthEncoding : int { kUint16 = 0, kFloat32 = 1 };

struct DepthView {
  const void* data = nullptr;
  int width = 0;
  int height = 0;
  std::size_t stride = 0;  // bytes from one row to the next
  DepthEncoding encoding = DepthEncoding::kFloat32;
  double metres_per_unit = 0.001;  // uint16 only: 0.001 for millimetres

  static DepthView Uint16(const std::uint16_t* data, int width, int height, std::size_t stride_bytes = 0,
                          double metres_per_unit = 0.001) {
    return {data,
            width,
            height,
            stride_bytes ? stride_bytes : sizeof(std::uint16_t) * width,
            DepthEncoding::kUint16,
            metres_per_unit};
  }
  static DepthView Float32(const float* data, int width, int height, std::size_t stride_bytes = 0) {
    return {data, width, height, stride_bytes ? stride_bytes : sizeof(float) * width, DepthEncoding::kFloat32, 1.0};
  }
  const unsigned char* Row(int y) const { return static_cast<const unsigned char*>(data) + stride * y; }
  // Depth in metres at (x, y); NaN where there is no value.
  float At(int x, int y) const {
    if (encoding == DepthEncoding::kUint16) {
      const std::uint16_t raw = reinterpret_cast<const std::uint16_t*>(Row(y))[x];
      return raw ? static_cast<float>(raw * metres_per_unit) : NAN;
    }
    const float z = reinterpret_cast<const float*>(Row(y))[x];
    return z > 0.0f ? z : NAN;
  }
};

// Throws InvalidArgument naming `argument` if the view is empty, has a null pointer, a stride shorter than a
// row, or a non-positive / non-finite scale.
void RequireValidDepth(const DepthView& depth, const char* argument);

}  // namespace stereorig
