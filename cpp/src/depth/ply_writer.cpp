// PLY 1.0 (binary little-endian or ASCII) with one vertex element: x y z float, then optional uchar red green
// blue and float nx ny nz. The order of the properties is what MeshLab, CloudCompare and Open3D expect.
#include <cstring>
#include <string>

#include "cloud_file.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/point_cloud_io.h"

namespace stereorig {

namespace {

// The host's bytes as they are: WritePly checks once that the host is little-endian (x86-64, aarch64 are).
void AppendLittleEndian(std::string* s, const void* p, std::size_t bytes) {
  s->append(static_cast<const char*>(p), bytes);
}

bool HostIsLittleEndian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

}  // namespace

std::size_t WritePly(const std::string& path, const PointCloudView& cloud, CloudEncoding encoding) {
  cloud_file::RequireCloud(cloud);
  const std::vector<std::size_t> keep = cloud_file::Selected(cloud, false);
  const bool binary = encoding == CloudEncoding::kBinary;
  std::string header = "ply\nformat ";
  header += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  header += "comment written by stereorig\n";
  header += "element vertex " + std::to_string(keep.size()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (cloud.rgb) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (cloud.normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  header += "end_header\n";

  std::string body;
  if (binary) {
    if (!HostIsLittleEndian()) throw Error("WritePly: binary output needs a little-endian host");
    body.reserve(keep.size() * (12 + (cloud.rgb ? 3 : 0) + (cloud.normals ? 12 : 0)));
    for (std::size_t i : keep) {
      AppendLittleEndian(&body, cloud.xyz + 3 * i, 12);
      if (cloud.rgb) AppendLittleEndian(&body, cloud.rgb + 3 * i, 3);
      if (cloud.normals) AppendLittleEndian(&body, cloud.normals + 3 * i, 12);
    }
  } else {
    body.reserve(keep.size() * 40);
    for (std::size_t i : keep) {
      for (int k = 0; k < 3; ++k) {
        if (k) body += ' ';
        cloud_file::AppendFloat(&body, cloud.xyz[3 * i + k]);
      }
      for (int k = 0; cloud.rgb && k < 3; ++k) {
        body += ' ';
        cloud_file::AppendUint(&body, cloud.rgb[3 * i + k]);
      }
      for (int k = 0; cloud.normals && k < 3; ++k) {
        body += ' ';
        cloud_file::AppendFloat(&body, cloud.normals[3 * i + k]);
      }
      body += '\n';
    }
  }
  cloud_file::WriteFile(path, header, body);
  return keep.size();
}

}  // namespace stereorig
