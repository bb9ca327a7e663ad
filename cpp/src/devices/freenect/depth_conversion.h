#pragma once
// Kinect v1 raw 11-bit depth code -> millimetres, for when the running libfreenect cannot convert with the
// device's own registration parameters (FREENECT_DEPTH_MM): fakenect, or a device whose parameters could not
// be read.
//
// The formula is the inverse-linear fit  z[m] = 1 / (kC1 * raw + kC0)  with kC1 = -0.0030711016 and
// kC0 = 3.3309495161 (Nicolas Burrus's Kinect calibration, the one most Kinect v1 tools use). Chosen over
// the OpenKinect tangent fit because it has the structure of the sensor: the raw code is an affine function
// of the speckle disparity, and triangulation makes disparity proportional to 1/z, so 1/z is affine in the
// raw code; the tangent fit is a purely empirical curve. The formula has an exact inverse, which dump
// writers use (tests/fakenect_dump.py, cpp/tests/devices/fakenect_dump_writer.h).
//
// Codes with no trustworthy depth give 0 mm: 2047 (the sensor's "no measurement"), codes >= 1085 (where
// 1/z <= 0: beyond infinity) and results above kMaxDepthMm (10 m, where one code step is > 30 cm; libfreenect
// caps its own millimetre output at the same 10 m).
#include <array>
#include <cstddef>
#include <cstdint>

namespace stereorig::devices::freenect {

constexpr double kC1 = -0.0030711016;  // 1/m per code
constexpr double kC0 = 3.3309495161;   // 1/m
constexpr std::uint16_t kNoMeasurementRaw = 2047;
constexpr double kMaxDepthMm = 10000.0;

// z in millimetres (not rounded); 0 for a code without depth.
double RawToMillimetres(int raw);
// The inverse: the (real-valued) raw code of a depth in millimetres. Round it to get a code.
double MillimetresToRaw(double mm);

// A 2048-entry table of round(RawToMillimetres(raw)), applied to whole frames.
class RawToMmTable {
 public:
  RawToMmTable();
  std::uint16_t operator[](std::uint16_t raw) const { return raw < table_.size() ? table_[raw] : 0; }
  void Convert(const std::uint16_t* raw, std::uint16_t* mm, std::size_t count) const;

 private:
  std::array<std::uint16_t, 2048> table_{};
};

}  // namespace stereorig::devices::freenect
