// Depth <-> colour registration. Each frame runs two passes per depth row:
//   A (branch-free, auto-vectorized): z -> colour-frame point (z * R ray + t, the rotated rays precomputed) ->
//     colour pixel through the colour model's distortion, in float;
//   B (scalar): splat each sample over its footprint with a z-buffer.
// The footprint half-widths come from the Jacobian of the depth-pixel -> colour-pixel map for points at
// infinity (precomputed per depth pixel) times Z_depth * a_z / Z_color = 1 - t_z / Z_color, the change of scale
// with distance; parallax differences between neighbours are covered by options.splat_margin.
#include "stereorig/depth/registration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "depth/registration_kernels.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/point_cloud.h"

namespace stereorig {

struct DepthColorRegistration::Impl {
  CameraModel depth_cam, color_cam;
  Rigid3d pose;
  RegistrationOptions opt;
  int dw = 0, dh = 0, cw = 0, ch = 0;
  std::vector<float> ax, ay, az;  // R * (x, y, 1) per depth pixel (NaN where the depth model does not invert)
  std::vector<float> hu, hv;      // footprint half-widths in colour pixels for points at infinity
  float t[3] = {0, 0, 0};
  float params[16] = {};
  float xmin = 0, xmax = 0, ymin = 0, ymax = 0;  // normalized region of the colour image (with a margin)

  // ColorToDepth samples each depth row kDelay rows after splatting it, once the z-buffer rows it reads are
  // final (checked: a later splat into them sends the frame to two full passes), so its projections live in a
  // ring of kRing rows that stays in cache instead of a frame's worth of them.
  static constexpr int kDelay = 24, kRing = 32;

  mutable std::mutex mutex;
  mutable std::vector<float> pu, pv, pz;      // colour pixel and colour-frame Z per depth sample: kRing rows or all
  mutable std::vector<std::int32_t> read_hi;  // per ring row: the last colour row its samples read
  mutable int pipeline_pause = 0;             // frames left on two passes after a frame whose geometry needed them
  mutable std::vector<float> zbuf;            // colour-size z-buffer (ColorToDepth)
  mutable std::vector<float> ru, rv, rz;      // one row of pass A (DepthToColor)
  mutable std::vector<std::int32_t> bounds;   // one row of footprints: x0 x1 y0 y1 planes of dw each
  mutable std::vector<std::int32_t> pixels;   // one row of one-pixel footprints (ProjectRow)
  mutable std::vector<std::uint32_t> rest;    // samples for the general colour path (ColorToDepth)

  void Build();
  template <typename Model, typename Raw>
  void ProjectRow(const DepthView& depth, int row, float* u, float* v, float* zc, std::int32_t* box,
                  std::int32_t* pixel, std::int32_t* write_lo, std::int32_t* read_hi_out) const;
  template <typename Model>
  void ProjectAnyRow(const DepthView& depth, int row, float* u, float* v, float* zc, std::int32_t* write_lo,
                     std::int32_t* read_hi_out) const;
  void SplatRow(const float* zc, const std::int32_t* box, const std::int32_t* pixel, float* out,
                std::size_t stride) const;
  template <typename Model>
  void Register(const DepthView& depth, float* out, std::size_t stride, bool keep_projections) const;
  void CheckDepth(const DepthView& depth) const;
  void RegisterAny(const DepthView& depth, float* out, std::size_t stride, bool keep_projections) const;
  template <typename Model>
  bool ColorToDepthPipelined(const DepthView& depth, const ColorView& color, std::uint8_t* out, std::uint8_t* valid,
                             std::size_t* assigned) const;
  std::size_t SampleAny(const ColorView& color, const float* u, const float* v, const float* z, std::size_t count,
                        std::uint8_t* out, std::uint8_t* valid) const;
  template <int C>
  std::size_t SampleSpan(const ColorView& color, const float* u, const float* v, const float* z, std::size_t count,
                         std::uint8_t* out, std::uint8_t* valid) const;
  template <int C>
  std::size_t SampleOne(const ColorView& color, float u, float v, float z, std::uint8_t* out,
                        std::uint8_t* valid) const;
};

void DepthColorRegistration::Impl::Build() {
  dw = depth_cam.width(), dh = depth_cam.height(), cw = color_cam.width(), ch = color_cam.height();
  const std::size_t n = static_cast<std::size_t>(dw) * dh;
  const DepthRayTable rays(depth_cam);
  ax.resize(n), ay.resize(n), az.resize(n), hu.resize(n), hv.resize(n);
  std::vector<double> dirs(3 * n), inf_px(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d a = pose.R * Eigen::Vector3d(rays.x()[i], rays.y()[i], 1.0);
    ax[i] = static_cast<float>(a.x()), ay[i] = static_cast<float>(a.y()), az[i] = static_cast<float>(a.z());
    for (int k = 0; k < 3; ++k) dirs[3 * i + k] = a[k];
  }
  color_cam.ProjectMany(dirs.data(), n, inf_px.data());
  // Jacobian of the infinity map by differences on the depth grid (one-sided at borders and next to NaN).
  const auto at = [&](int x, int y, int k) { return inf_px[2 * (static_cast<std::size_t>(y) * dw + x) + k]; };
  const auto diff = [&](int x, int y, int dx, int dy, int k) {
    const bool has_prev = x - dx >= 0 && y - dy >= 0 && std::isfinite(at(x - dx, y - dy, k));
    const bool has_next = x + dx < dw && y + dy < dh && std::isfinite(at(x + dx, y + dy, k));
    if (has_prev && has_next) return 0.5 * (at(x + dx, y + dy, k) - at(x - dx, y - dy, k));
    if (has_next) return at(x + dx, y + dy, k) - at(x, y, k);
    if (has_prev) return at(x, y, k) - at(x - dx, y - dy, k);
    return std::numeric_limits<double>::quiet_NaN();
  };
  const double fallback_u = 0.5 * color_cam.fx() / depth_cam.fx(), fallback_v = 0.5 * color_cam.fy() / depth_cam.fy();
  for (int y = 0; y < dh; ++y) {
    for (int x = 0; x < dw; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * dw + x;
      double h_u = 0.5 * (std::abs(diff(x, y, 1, 0, 0)) + std::abs(diff(x, y, 0, 1, 0)));
      double h_v = 0.5 * (std::abs(diff(x, y, 1, 0, 1)) + std::abs(diff(x, y, 0, 1, 1)));
      hu[i] = static_cast<float>(std::isfinite(h_u) ? h_u : fallback_u);
      hv[i] = static_cast<float>(std::isfinite(h_v) ? h_v : fallback_v);
    }
  }
  for (int k = 0; k < 3; ++k) t[k] = static_cast<float>(pose.t[k]);
  for (int k = 0; k < color_cam.num_params(); ++k) params[k] = static_cast<float>(color_cam.params()[k]);
  // The colour image's extent on the normalized plane, from its border pixels: projections are only trusted
  // there (high-order distortion folds back into the image far outside it).
  std::vector<double> border;
  for (int x = 0; x <= cw; x += 4)
    border.insert(border.end(), {double(std::min(x, cw - 1)), 0.0, double(std::min(x, cw - 1)), ch - 1.0});
  for (int y = 0; y <= ch; y += 4)
    border.insert(border.end(), {0.0, double(std::min(y, ch - 1)), cw - 1.0, double(std::min(y, ch - 1))});
  std::vector<double> out(border.size() / 2 * 3);
  color_cam.UnprojectMany(border.data(), border.size() / 2, out.data());
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (std::size_t i = 0; i < out.size() / 3; ++i) {
    if (!std::isfinite(out[3 * i])) continue;
    lo_x = std::min(lo_x, out[3 * i]), hi_x = std::max(hi_x, out[3 * i]);
    lo_y = std::min(lo_y, out[3 * i + 1]), hi_y = std::max(hi_y, out[3 * i + 1]);
  }
  Require(lo_x < hi_x && lo_y < hi_y, "color_camera", "a model that inverts on its image border");
  const double mx = 0.05 * (hi_x - lo_x), my = 0.05 * (hi_y - lo_y);
  xmin = static_cast<float>(lo_x - mx), xmax = static_cast<float>(hi_x + mx);
  ymin = static_cast<float>(lo_y - my), ymax = static_cast<float>(hi_y + my);
  ru.resize(dw), rv.resize(dw), rz.resize(dw), bounds.resize(4 * static_cast<std::size_t>(dw)), pixels.resize(dw);
}

namespace {
// floor / ceil to int without libm calls (baseline x86-64 has no rounding instruction) and without branches, so
// that they vectorize; |a| < 2^30 here (projections are limited to the colour image's normalized region).
inline std::int32_t FloorToInt(float a) {
  const std::int32_t i = static_cast<std::int32_t>(a);
  return i - static_cast<std::int32_t>(a < static_cast<float>(i));
}
inline std::int32_t CeilToInt(float a) {
  const std::int32_t i = static_cast<std::int32_t>(a);
  return i + static_cast<std::int32_t>(a > static_cast<float>(i));
}
constexpr float kMaxHalfWidth = 8.0f;  // a sample closer than the baseline would otherwise cover the image
}  // namespace

// Cloned for AVX2 (chosen at load time on CPUs that have it): twice the lanes of the baseline's SSE2. Without
// FMA, so both clones round alike and every CPU gives the same projections.
template <typename Model, typename Raw>
__attribute__((target_clones("avx2", "default"))) void DepthColorRegistration::Impl::ProjectRow(
    const DepthView& depth, int row, float* __restrict u, float* __restrict v, float* __restrict zc,
    std::int32_t* __restrict box, std::int32_t* __restrict pixel, std::int32_t* write_lo,
    std::int32_t* read_hi_out) const {
  const Raw* __restrict raw = reinterpret_cast<const Raw*>(depth.Row(row));
  const std::size_t base = static_cast<std::size_t>(row) * dw;
  const float* __restrict rx = ax.data() + base;
  const float* __restrict ry = ay.data() + base;
  const float* __restrict rzz = az.data() + base;
  const float* __restrict fu = hu.data() + base;
  const float* __restrict fv = hv.data() + base;
  std::int32_t* __restrict x0 = box;
  std::int32_t* __restrict x1 = box + dw;
  std::int32_t* __restrict y0 = box + 2 * dw;
  std::int32_t* __restrict y1 = box + 3 * dw;
  const float scale = std::is_same_v<Raw, float> ? 1.0f : static_cast<float>(depth.metres_per_unit);
  const float t0 = t[0], t1 = t[1], t2 = t[2];
  const float fx = params[0], fy = params[1], cx = params[2], cy = params[3];
  const float* d = params + 4;
  const float x_lo = xmin, x_hi = xmax, y_lo = ymin, y_hi = ymax;
  const float margin = static_cast<float>(opt.splat_margin);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::int32_t w_hi = cw - 1, h_hi = ch - 1;
  const std::int32_t by_offset = cw <= 0x8000 && ch <= 0x8000 ? 1 : 0;  // else every footprint by its box
  // The first colour row this row's splats write and the last one its samples read (ColorToDepth's pipeline).
  std::int32_t lo = std::numeric_limits<std::int32_t>::max(), hi = std::numeric_limits<std::int32_t>::min();
  // Written without branches (bitwise & on the tests, selects) so that GCC vectorizes it at -O3.
  for (int i = 0; i < dw; ++i) {
    const float z = static_cast<float>(raw[i]) * scale;  // uint16 0 -> 0; float NaN stays NaN: both fail z > 0
    const float X = z * rx[i] + t0, Y = z * ry[i] + t1, Z = z * rzz[i] + t2;
    const float iz = 1.0f / Z;
    const float x = X * iz, y = Y * iz;
    const bool inside = (z > 0.0f) & (Z > 0.0f) & (x >= x_lo) & (x <= x_hi) & (y >= y_lo) & (y <= y_hi);
    float xd, yd;
    Model::Distort(d, x, y, &xd, &yd);
    const float pu = fx * xd + cx, pv = fy * yd + cy;
    u[i] = pu;
    v[i] = pv;
    zc[i] = inside ? Z : nan;
    // Footprint: the half-widths at infinity scaled by Z_depth a_z / Z_color = 1 - t_z / Z_color.
    const float ratio = 1.0f - t2 * iz;
    const float h_u = std::min(fu[i] * ratio + margin, kMaxHalfWidth);
    const float h_v = std::min(fv[i] * ratio + margin, kMaxHalfWidth);
    const float cu = inside ? pu : -1e6f, cv = inside ? pv : -1e6f;  // outside: an empty box, no NaN to int
    // Clipped to the colour image here, in vectors, rather than per sample in the splat.
    const std::int32_t bx0 = std::max(CeilToInt(cu - h_u), 0), bx1 = std::min(FloorToInt(cu + h_u), w_hi);
    const std::int32_t by0 = std::max(CeilToInt(cv - h_v), 0), by1 = std::min(FloorToInt(cv + h_v), h_hi);
    x0[i] = bx0, x1[i] = bx1, y0[i] = by0, y1[i] = by1;
    // Most footprints are one pixel (the colour camera's pixels are about the depth camera's size): its
    // row << 16 | column, so that the splat does no more than a load, a min and a store for it. -1: nothing
    // to splat (samples not inside have empty boxes); -2: the footprint's box. Integer tests, one select and no
    // multiply (baseline x86-64 has no 32-bit vector multiply), so that GCC vectorizes it.
    const std::int32_t nonempty = static_cast<std::int32_t>(bx0 <= bx1) & static_cast<std::int32_t>(by0 <= by1);
    const std::int32_t one = static_cast<std::int32_t>(bx0 == bx1) & static_cast<std::int32_t>(by0 == by1) & by_offset;
    pixel[i] = one ? (by0 << 16) | bx0 : -1 - nonempty;
    lo = std::min(lo, by0 | ((nonempty - 1) & 0x7FFFFFFF));  // by0 >= 0, or INT32_MAX for no footprint
    // Samples read rows floor(v) and floor(v) + 1; trunc(v) >= floor(v) bounds them (and, unlike floor here,
    // lets GCC vectorize the loop). -1e6 for samples not inside.
    hi = std::max(hi, static_cast<std::int32_t>(cv) + 1);
  }
  *write_lo = lo, *read_hi_out = hi;
}

void DepthColorRegistration::Impl::SplatRow(const float* zc, const std::int32_t* box, const std::int32_t* pixel,
                                            float* out, std::size_t stride) const {
  const std::int32_t* bx0 = box;
  const std::int32_t* bx1 = box + dw;
  const std::int32_t* by0 = box + 2 * dw;
  const std::int32_t* by1 = box + 3 * dw;
  for (int i = 0; i < dw; ++i) {
    const std::int32_t p = pixel[i];
    if (p >= 0) {  // one pixel: nearly every sample
      float& o = out[static_cast<std::size_t>(p >> 16) * stride + static_cast<std::size_t>(p & 0xFFFF)];
      o = std::min(o, zc[i]);
      continue;
    }
    if (p == -1) continue;  // no sample, behind the camera, outside the colour view or an empty footprint
    const float z = zc[i];
    const std::int32_t x0 = bx0[i], x1 = bx1[i], y0 = by0[i], y1 = by1[i];  // clipped to the image, not empty
    float* o = out + static_cast<std::size_t>(y0) * stride;
    if (x1 - x0 <= 1 && y1 - y0 <= 1) {  // at most 2 x 2 pixels: no loops
      // All four loads before the stores: a footprint of one row repeats addresses, and updating them one
      // after another made each load wait for the previous store. Repeated addresses get equal values.
      float* o1 = o + (y1 - y0) * stride;
      const float a = std::min(o[x0], z), b = std::min(o[x1], z), c = std::min(o1[x0], z), d = std::min(o1[x1], z);
      o[x0] = a, o[x1] = b, o1[x0] = c, o1[x1] = d;
      continue;
    }
    for (int y = y0; y <= y1; ++y, o += stride) {
      for (int x = x0; x <= x1; ++x) o[x] = std::min(o[x], z);
    }
  }
}

template <typename Model>
void DepthColorRegistration::Impl::ProjectAnyRow(const DepthView& depth, int row, float* u, float* v, float* zc,
                                                 std::int32_t* write_lo, std::int32_t* read_hi_out) const {
  if (depth.encoding == DepthEncoding::kUint16) {
    ProjectRow<Model, std::uint16_t>(depth, row, u, v, zc, bounds.data(), pixels.data(), write_lo, read_hi_out);
  } else {
    ProjectRow<Model, float>(depth, row, u, v, zc, bounds.data(), pixels.data(), write_lo, read_hi_out);
  }
}

template <typename Model>
void DepthColorRegistration::Impl::Register(const DepthView& depth, float* out, std::size_t stride,
                                            bool keep_projections) const {
  for (int y = 0; y < ch; ++y) std::fill_n(out + static_cast<std::size_t>(y) * stride, cw, INFINITY);
  for (int row = 0; row < dh; ++row) {
    float *u = ru.data(), *v = rv.data(), *z = rz.data();
    if (keep_projections) {
      const std::size_t base = static_cast<std::size_t>(row) * dw;
      u = pu.data() + base, v = pv.data() + base, z = pz.data() + base;
    }
    std::int32_t write_lo, read_hi_row;
    ProjectAnyRow<Model>(depth, row, u, v, z, &write_lo, &read_hi_row);
    SplatRow(z, bounds.data(), pixels.data(), out, stride);
  }
  if (keep_projections) return;  // ColorToDepth's z-buffer: INF (nothing landed) fails its tests as NaN would
  for (int y = 0; y < ch; ++y) {
    float* o = out + static_cast<std::size_t>(y) * stride;
    for (int x = 0; x < cw; ++x) o[x] = o[x] == INFINITY ? NAN : o[x];
  }
}

void DepthColorRegistration::Impl::CheckDepth(const DepthView& depth) const {
  RequireValidDepth(depth, "depth");
  Require(depth.width == dw && depth.height == dh, "depth",
          "the depth camera's size " + std::to_string(dw) + "x" + std::to_string(dh) + ", got " +
              std::to_string(depth.width) + "x" + std::to_string(depth.height));
}

void DepthColorRegistration::Impl::RegisterAny(const DepthView& depth, float* out, std::size_t stride,
                                               bool keep_projections) const {
  CheckDepth(depth);
  DispatchModel(color_cam.model(),
                [&](auto model) { Register<decltype(model)>(depth, out, stride, keep_projections); });
}

// Colour-to-depth in one pass over the rows: project and splat row r, then sample row r - kDelay, whose
// z-buffer rows no later splat may touch. False (the output partly written) when one would: the colour camera
// sees the depth rows too steeply for the delay (a rolled camera, strong parallax across rows).
template <typename Model>
bool DepthColorRegistration::Impl::ColorToDepthPipelined(const DepthView& depth, const ColorView& color,
                                                         std::uint8_t* out, std::uint8_t* valid,
                                                         std::size_t* assigned) const {
  std::fill(zbuf.begin(), zbuf.end(), INFINITY);
  const std::size_t C = static_cast<std::size_t>(color.channels);
  std::int32_t read_so_far = std::numeric_limits<std::int32_t>::min();  // the last colour row sampled rows read
  std::size_t count = 0;
  for (int row = 0; row < dh + kDelay; ++row) {
    if (row < dh) {
      const std::size_t at = static_cast<std::size_t>(row % kRing) * dw;
      std::int32_t write_lo;
      ProjectAnyRow<Model>(depth, row, pu.data() + at, pv.data() + at, pz.data() + at, &write_lo,
                           &read_hi[row % kRing]);
      if (write_lo <= read_so_far) return false;
      SplatRow(pz.data() + at, bounds.data(), pixels.data(), zbuf.data(), static_cast<std::size_t>(cw));
    }
    const int done = row - kDelay;  // every splat that can reach this row's reads has been made
    if (done < 0) continue;
    const std::size_t at = static_cast<std::size_t>(done % kRing) * dw, first = static_cast<std::size_t>(done) * dw;
    count += SampleAny(color, pu.data() + at, pv.data() + at, pz.data() + at, static_cast<std::size_t>(dw),
                       out + first * C, valid ? valid + first : nullptr);
    read_so_far = std::max(read_so_far, read_hi[done % kRing]);
  }
  *assigned = count;
  return true;
}

std::size_t DepthColorRegistration::Impl::SampleAny(const ColorView& color, const float* u, const float* v,
                                                    const float* z, std::size_t count, std::uint8_t* out,
                                                    std::uint8_t* valid) const {
  switch (color.channels) {
    case 1: return SampleSpan<1>(color, u, v, z, count, out, valid);
    case 3: return SampleSpan<3>(color, u, v, z, count, out, valid);
    default: return SampleSpan<4>(color, u, v, z, count, out, valid);
  }
}

// Colours of `count` depth samples against the z-buffer: samples inside a surface in SIMD
// (registration_kernels.h), the others right after them by the general definition, while their z-buffer and
// colour pixels are still in cache.
template <int C>
std::size_t DepthColorRegistration::Impl::SampleSpan(const ColorView& color, const float* u, const float* v,
                                                     const float* z, std::size_t count, std::uint8_t* out,
                                                     std::uint8_t* valid) const {
  if (rest.size() < count) rest.resize(count);
  depth_kernels::SurfaceSamples s;
  s.u = u, s.v = v, s.z = z, s.count = count;
  s.zbuf = zbuf.data(), s.width = cw, s.height = ch, s.tolerance = static_cast<float>(opt.occlusion_tolerance);
  s.color = color.data, s.stride = color.stride, s.channels = C;
  std::size_t assigned = 0;
  const std::size_t in_rest = depth_kernels::SampleSurfaceColors(s, out, valid, rest.data(), &assigned);
  for (std::size_t k = 0; k < in_rest; ++k) {
    const std::size_t i = rest[k];
    assigned += SampleOne<C>(color, u[i], v[i], z[i], out + i * C, valid ? valid + i : nullptr);
  }
  return assigned;
}

// One sample by the general definition: at edges, occlusions and the image border (and the kernels' leftovers).
template <int C>
std::size_t DepthColorRegistration::Impl::SampleOne(const ColorView& color, float u, float v, float z,
                                                    std::uint8_t* out, std::uint8_t* valid) const {
  const float tol = static_cast<float>(opt.occlusion_tolerance);
  const float* zb = zbuf.data();
  if (!(z > 0.0f)) return 0;
  const int x0 = FloorToInt(u), y0 = FloorToInt(v);
  if (x0 < -1 || y0 < -1 || x0 >= cw || y0 >= ch) return 0;
  const float fu = u - x0, fv = v - y0, limit = tol * z;
  // The 2 x 2 colour pixels around the projection: which of them show this sample's surface (z-buffer depth
  // within the tolerance; INF or NaN - nothing landed - never does). Pixels off the image count as not showing it.
  bool same[4];
  for (int k = 0; k < 4; ++k) {
    const int x = x0 + (k & 1), y = y0 + (k >> 1);
    same[k] = x >= 0 && y >= 0 && x < cw && y < ch && std::abs(zb[static_cast<std::size_t>(y) * cw + x] - z) <= limit;
  }
  // Visible when the nearest colour pixel shows this surface; blend only the neighbours that show it too, with
  // the kernels' 1/16-pixel weights. Where all four do, the weights sum to 256 and this is the kernels'
  // arithmetic exactly.
  if (!same[(fu >= 0.5f ? 1 : 0) + (fv >= 0.5f ? 2 : 0)]) return 0;
  const int iu = static_cast<int>(16.0f * fu + 0.5f), iv = static_cast<int>(16.0f * fv + 0.5f);
  const int wx[2] = {16 - iu, iu}, wy[2] = {16 - iv, iv};
  int wsum = 0, acc[C] = {};
  for (int k = 0; k < 4; ++k) {
    if (!same[k]) continue;  // also keeps reads inside the image on its border
    const int w = wx[k & 1] * wy[k >> 1];
    const std::uint8_t* px = color.data + static_cast<std::size_t>(y0 + (k >> 1)) * color.stride +
                             static_cast<std::size_t>(x0 + (k & 1)) * C;
    wsum += w;
    for (int c = 0; c < C; ++c) acc[c] += w * px[c];
  }
  if (wsum == 0) return 0;  // not reached: the nearest pixel's weight is at least 8 * 8
  for (int c = 0; c < C; ++c) out[c] = static_cast<std::uint8_t>((acc[c] + wsum / 2) / wsum);
  if (valid) *valid = 1;
  return 1;
}

DepthColorRegistration::DepthColorRegistration(const CameraModel& depth_camera, const CameraModel& color_camera,
                                               const Rigid3d& color_from_depth, const RegistrationOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Require(depth_camera.width() > 0 && depth_camera.height() > 0, "depth_camera", "a non-empty image size");
  Require(color_camera.width() > 0 && color_camera.height() > 0, "color_camera", "a non-empty image size");
  Require(color_from_depth.R.allFinite() && color_from_depth.t.allFinite() &&
              (color_from_depth.R.transpose() * color_from_depth.R - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "color_from_depth", "a finite rigid transform (orthonormal R)");
  Require(options.occlusion_tolerance >= 0.0 && options.occlusion_tolerance < 1.0, "occlusion_tolerance",
          "a fraction of the depth in [0, 1)");
  Require(options.splat_margin >= 0.0 && options.splat_margin <= 2.0, "splat_margin", "0 to 2 pixels");
  impl_->depth_cam = depth_camera;
  impl_->color_cam = color_camera;
  impl_->pose = color_from_depth;
  impl_->opt = options;
  impl_->Build();
}

DepthColorRegistration::~DepthColorRegistration() = default;

const CameraModel& DepthColorRegistration::depth_camera() const { return impl_->depth_cam; }
const CameraModel& DepthColorRegistration::color_camera() const { return impl_->color_cam; }
const Rigid3d& DepthColorRegistration::color_from_depth() const { return impl_->pose; }
const RegistrationOptions& DepthColorRegistration::options() const { return impl_->opt; }

void DepthColorRegistration::DepthToColor(const DepthView& depth, float* out, std::size_t out_stride) const {
  Require(out != nullptr, "out", "an output buffer");
  const std::size_t stride = out_stride ? out_stride : static_cast<std::size_t>(impl_->cw);
  Require(stride >= static_cast<std::size_t>(impl_->cw), "out_stride", "at least the colour image's width");
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->RegisterAny(depth, out, stride, false);
}

std::size_t DepthColorRegistration::ColorToDepth(const DepthView& depth, const ColorView& color, std::uint8_t* out,
                                                 std::uint8_t* valid) const {
  Impl& m = *impl_;
  Require(color.data != nullptr && color.width == m.cw && color.height == m.ch, "color",
          "the colour camera's size " + std::to_string(m.cw) + "x" + std::to_string(m.ch) + ", got " +
              std::to_string(color.width) + "x" + std::to_string(color.height));
  Require(color.channels == 1 || color.channels == 3 || color.channels == 4, "color", "1, 3 or 4 channels");
  Require(color.stride >= static_cast<std::size_t>(color.width) * color.channels, "color",
          "rows of width * channels bytes");
  Require(out != nullptr, "out", "an output buffer");
  m.CheckDepth(depth);
  std::lock_guard<std::mutex> lock(m.mutex);
  m.zbuf.resize(static_cast<std::size_t>(m.cw) * m.ch);
  std::size_t assigned = 0;
  if (m.opt.row_pipeline) {
    if (m.pipeline_pause == 0) {
      const std::size_t ring = static_cast<std::size_t>(Impl::kRing) * m.dw;
      if (m.pu.size() < ring) m.pu.resize(ring), m.pv.resize(ring), m.pz.resize(ring);
      m.read_hi.resize(Impl::kRing);
      bool done = false;
      DispatchModel(m.color_cam.model(), [&](auto model) {
        done = m.ColorToDepthPipelined<decltype(model)>(depth, color, out, valid, &assigned);
      });
      if (done) return assigned;
      m.pipeline_pause = 30;  // this rig's geometry (or this scene) needs two passes: try again in 30 frames
    } else {
      --m.pipeline_pause;
    }
  }
  // Two passes: project and splat every row, then sample every row (in chunks, each one's leftovers right
  // after it while their pixels are in cache).
  constexpr std::size_t kChunk = 4096;  // a multiple of every vector width: only the last chunk has a tail
  const std::size_t n = static_cast<std::size_t>(m.dw) * m.dh, C = static_cast<std::size_t>(color.channels);
  m.pu.resize(n), m.pv.resize(n), m.pz.resize(n);
  DispatchModel(m.color_cam.model(), [&](auto model) {  // depth already checked above
    m.Register<decltype(model)>(depth, m.zbuf.data(), m.cw, true);
  });
  assigned = 0;
  for (std::size_t first = 0; first < n; first += kChunk) {
    assigned += m.SampleAny(color, m.pu.data() + first, m.pv.data() + first, m.pz.data() + first,
                            std::min(kChunk, n - first), out + first * C, valid ? valid + first : nullptr);
  }
  return assigned;
}

}  // namespace stereorig
