// Normals of an organized cloud from its 4-neighbours: the image grid gives the neighbourhood for free, and a
// depth-jump test keeps tangents from bridging a foreground and the background behind it.
#include <cmath>

#include "stereorig/core/error.h"
#include "stereorig/depth/point_cloud.h"

namespace stereorig {
namespace {

inline bool Finite(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// Tangent at `c` from its neighbours `a` (before) and `b` (after), either may be null: central difference when
// both are usable, one-sided when one is. NaN points fail the jump test (comparisons with NaN are false).
inline bool Tangent(const float* a, const float* c, const float* b, float jump, float* t) {
  const float limit = jump * c[2];
  const bool use_a = a && std::abs(a[2] - c[2]) <= limit && Finite(a);
  const bool use_b = b && std::abs(b[2] - c[2]) <= limit && Finite(b);
  if (!use_a && !use_b) return false;
  const float* lo = use_a ? a : c;
  const float* hi = use_b ? b : c;
  for (int k = 0; k < 3; ++k) t[k] = hi[k] - lo[k];
  return true;
}

}  // namespace

std::size_t OrganizedNormals(const float* points, int width, int height, float* normals, double max_relative_jump) {
  Require(points != nullptr && normals != nullptr && width > 0 && height > 0, "points", "a non-empty organized cloud");
  Require(max_relative_jump > 0.0, "max_relative_jump", "a positive fraction of the depth");
  const float jump = static_cast<float>(max_relative_jump);
  std::size_t valid = 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      const float* c = points + 3 * i;
      float* n = normals + 3 * i;
      n[0] = n[1] = n[2] = NAN;
      if (!Finite(c)) continue;
      float tu[3], tv[3];
      if (!Tangent(u > 0 ? c - 3 : nullptr, c, u + 1 < width ? c + 3 : nullptr, jump, tu)) continue;
      if (!Tangent(v > 0 ? c - 3 * width : nullptr, c, v + 1 < height ? c + 3 * width : nullptr, jump, tv)) continue;
      double nx = double(tu[1]) * tv[2] - double(tu[2]) * tv[1];
      double ny = double(tu[2]) * tv[0] - double(tu[0]) * tv[2];
      double nz = double(tu[0]) * tv[1] - double(tu[1]) * tv[0];
      const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (!(len > 0.0)) continue;
      const double s = (nx * c[0] + ny * c[1] + nz * c[2] > 0.0 ? -1.0 : 1.0) / len;  // towards the camera
      n[0] = static_cast<float>(nx * s);
      n[1] = static_cast<float>(ny * s);
      n[2] = static_cast<float>(nz * s);
      ++valid;
    }
  }
  return valid;
}

}  // namespace stereorig
