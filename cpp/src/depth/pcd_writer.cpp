// PCD v0.7 as PCL reads and writes it: ascii (one point per line) or binary (packed records, no padding).
#include <cstring>
#include <string>

#include "cloud_file.h"
#include "stereorig/depth/point_cloud_io.h"

namespace stereorig {

namespace {

std::uint32_t PackRgb(const std::uint8_t* c) {
  return (static_cast<std::uint32_t>(c[0]) << 16) | (static_cast<std::uint32_t>(c[1]) << 8) | c[2];
}

}  // namespace

std::size_t WritePcd(const std::string& path, const PointCloudView& cloud, CloudEncoding encoding,
                     bool keep_organized) {
  cloud_file::RequireCloud(cloud);
  const bool organized = keep_organized && cloud.height > 1;
  const std::vector<std::size_t> keep = cloud_file::Selected(cloud, organized);
  const bool binary = encoding == CloudEncoding::kBinary;

  std::string fields = "x y z", size = "4 4 4", type = "F F F", count = "1 1 1";
  if (cloud.rgb) fields += " rgb", size += " 4", type += " U", count += " 1";
  if (cloud.normals) fields += " normal_x normal_y normal_z", size += " 4 4 4", type += " F F F", count += " 1 1 1";
  std::string header = "# .PCD v0.7 - Point Cloud Data file format (written by stereorig)\nVERSION 0.7\n";
  header += "FIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count + "\n";
  header += "WIDTH " + std::to_string(organized ? cloud.width : keep.size()) + "\n";
  header += "HEIGHT " + std::to_string(organized ? cloud.height : 1) + "\n";
  header += "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(keep.size()) + "\n";
  header += binary ? "DATA binary\n" : "DATA ascii\n";

  std::string body;
  if (binary) {
    body.reserve(keep.size() * (12 + (cloud.rgb ? 4 : 0) + (cloud.normals ? 12 : 0)));
    for (std::size_t i : keep) {
      body.append(reinterpret_cast<const char*>(cloud.xyz + 3 * i), 12);
      if (cloud.rgb) {
        const std::uint32_t rgb = PackRgb(cloud.rgb + 3 * i);
        body.append(reinterpret_cast<const char*>(&rgb), 4);
      }
      if (cloud.normals) body.append(reinterpret_cast<const char*>(cloud.normals + 3 * i), 12);
    }
  } else {
    body.reserve(keep.size() * 40);
    for (std::size_t i : keep) {
      for (int k = 0; k < 3; ++k) {
        if (k) body += ' ';
        cloud_file::AppendFloat(&body, cloud.xyz[3 * i + k]);
      }
      if (cloud.rgb) {
        body += ' ';
        cloud_file::AppendUint(&body, PackRgb(cloud.rgb + 3 * i));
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
