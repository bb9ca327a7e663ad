#pragma once
// Shared by the PLY and PCD writers: which points go into the file, number formatting, the guarded file write.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "stereorig/depth/point_cloud_io.h"

namespace stereorig::cloud_file {

inline bool FinitePoint(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// Indices of the points to store: all of them (keep_all) or the finite ones.
std::vector<std::size_t> Selected(const PointCloudView& cloud, bool keep_all);

// Appends the shortest decimal that reads back as exactly `v` ("nan" for NaN).
inline void AppendFloat(std::string* s, float v) {
  char buf[32];
  if (std::isnan(v)) {
    s->append("nan");
    return;
  }
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s->append(buf, r.ptr);
}
inline void AppendUint(std::string* s, std::uint32_t v) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s->append(buf, r.ptr);
}

// Checks the view (InvalidArgument naming "points").
void RequireCloud(const PointCloudView& cloud);
// Writes header + body to `path`; DeviceError naming the path when that fails.
void WriteFile(const std::string& path, const std::string& header, const std::string& body);

}  // namespace stereorig::cloud_file
