// Depth to points through a per-camera ray table: the exact unprojection (Newton on the distortion) is paid once
// per camera, each frame is then three multiplies per pixel.
#include "stereorig/depth/point_cloud.h"

#include <cmath>
#include <string>
#include <type_traits>

#include "stereorig/core/error.h"

namespace stereorig {

DepthRayTable::DepthRayTable(const CameraModel& camera) : camera_(camera) {
  const int w = camera.width(), h = camera.height();
  Require(w > 0 && h > 0, "camera", "a camera model with a non-empty image size");
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<double> pixels(2 * n), rays(3 * n);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      pixels[2 * i] = u;
      pixels[2 * i + 1] = v;
    }
  }
  num_invalid_ = camera.UnprojectMany(pixels.data(), n, rays.data());
  x_.resize(n);
  y_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    x_[i] = static_cast<float>(rays[3 * i]);
    y_[i] = static_cast<float>(rays[3 * i + 1]);
  }
}

namespace {

void RequireSameSize(const DepthRayTable& rays, const DepthView& depth) {
  RequireValidDepth(depth, "depth");
  Require(depth.width == rays.width() && depth.height == rays.height(), "depth",
          "the camera's size " + std::to_string(rays.width()) + "x" + std::to_string(rays.height()) + ", got " +
              std::to_string(depth.width) + "x" + std::to_string(depth.height));
}

template <typename Raw>
std::size_t Unproject(const DepthRayTable& rays, const DepthView& depth, float* out, const DepthRange& range) {
  const int w = depth.width, h = depth.height;
  const float lo = static_cast<float>(range.min_depth), hi = static_cast<float>(range.max_depth);
  const float scale = static_cast<float>(depth.metres_per_unit);
  std::size_t valid = 0;
  for (int v = 0; v < h; ++v) {
    const Raw* row = reinterpret_cast<const Raw*>(depth.Row(v));
    const float* rx = rays.x() + static_cast<std::size_t>(v) * w;
    const float* ry = rays.y() + static_cast<std::size_t>(v) * w;
    float* o = out + static_cast<std::size_t>(v) * w * 3;
    for (int u = 0; u < w; ++u) {
      float z;
      if constexpr (std::is_same_v<Raw, std::uint16_t>) {
        z = row[u] ? row[u] * scale : NAN;
      } else {
        z = row[u] > 0.0f ? row[u] : NAN;
      }
      if (!(z >= lo && z <= hi)) z = NAN;
      const float x = rx[u] * z, y = ry[u] * z;
      const bool ok = std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
      o[3 * u] = ok ? x : NAN;
      o[3 * u + 1] = ok ? y : NAN;
      o[3 * u + 2] = ok ? z : NAN;
      valid += ok;
    }
  }
  return valid;
}

}  // namespace

std::size_t DepthToOrganizedPoints(const DepthRayTable& rays, const DepthView& depth, float* out,
                                   const DepthRange& range) {
  RequireSameSize(rays, depth);
  Require(!(range.min_depth > range.max_depth) && range.min_depth >= 0.0, "min_depth", "0 <= min_depth <= max_depth");
  if (depth.encoding == DepthEncoding::kUint16) return Unproject<std::uint16_t>(rays, depth, out, range);
  return Unproject<float>(rays, depth, out, range);
}

void CompactPoints(const float* points, std::size_t count, std::vector<float>* xyz, std::vector<std::uint32_t>* index) {
  xyz->clear();
  index->clear();
  xyz->reserve(3 * count);
  index->reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const float* p = points + 3 * i;
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
    xyz->insert(xyz->end(), p, p + 3);
    index->push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace stereorig
