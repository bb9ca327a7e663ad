#pragma once
// Point-cloud files: PLY (binary little-endian or ASCII) and PCD v0.7 (ASCII or binary), with xyz float32,
// optional rgb (uint8 x 3) and optional normals (float32 x 3).
//   PLY: vertex properties x y z [red green blue] [nx ny nz]; points with a non-finite coordinate are skipped.
//   PCD: FIELDS x y z [rgb] [normal_x normal_y normal_z]; rgb is PCL's packed 0x00RRGGBB as TYPE U SIZE 4.
//        Organized (height > 1, keep_organized): WIDTH W HEIGHT H with the NaN points kept (PCL's convention);
//        otherwise the finite points only, HEIGHT 1.
#include <cstddef>
#include <cstdint>
#include <string>

namespace stereorig {

struct PointCloudView {
  const float* xyz = nullptr;         // count x 3
  const std::uint8_t* rgb = nullptr;  // count x 3 (R, G, B) or null
  const float* normals = nullptr;     // count x 3 or null
  std::size_t width = 0;              // count = width * height
  std::size_t height = 1;             // > 1: an organized cloud (row-major)
  std::size_t count() const { return width * height; }
};

enum class CloudEncoding : int { kBinary = 0, kAscii = 1 };

// Writes the file and returns the number of points stored. Throws DeviceError (Python: OSError) when the file
// cannot be written, InvalidArgument for an empty view.
std::size_t WritePly(const std::string& path, const PointCloudView& cloud, CloudEncoding encoding);
std::size_t WritePcd(const std::string& path, const PointCloudView& cloud, CloudEncoding encoding,
                     bool keep_organized = true);

}  // namespace stereorig
