#include "cloud_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "stereorig/core/error.h"

namespace stereorig::cloud_file {

std::vector<std::size_t> Selected(const PointCloudView& cloud, bool keep_all) {
  std::vector<std::size_t> keep;
  keep.reserve(cloud.count());
  for (std::size_t i = 0; i < cloud.count(); ++i) {
    if (keep_all || FinitePoint(cloud.xyz + 3 * i)) keep.push_back(i);
  }
  return keep;
}

void RequireCloud(const PointCloudView& cloud) {
  Require(cloud.xyz != nullptr && cloud.width > 0 && cloud.height > 0, "points", "a non-empty point cloud");
}

void WriteFile(const std::string& path, const std::string& header, const std::string& body) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw DeviceError(path + ": cannot open for writing: " + std::strerror(errno));
  const bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size() &&
                  std::fwrite(body.data(), 1, body.size(), f) == body.size();
  const int saved = errno;
  if (std::fclose(f) != 0 || !ok) throw DeviceError(path + ": write failed: " + std::strerror(ok ? errno : saved));
}

}  // namespace stereorig::cloud_file
