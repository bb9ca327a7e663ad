#include "cloud_file.h"

#include "stereorig/core/atomic_file.h"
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
  AtomicFile file(path);
  file.Write(header);
  file.Write(body);
  file.Commit();
}

}  // namespace stereorig::cloud_file
