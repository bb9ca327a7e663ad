#pragma once
// The analytic scene the stereorig virtual camera (an OpenNI2 driver) images, shared by the driver and the
// tests: a test computes the pixels it expects from these functions, independently of the driver's stream,
// cropping, mirroring and packing code. Header-only, no OpenNI2 or stereorig dependency.
//
// Geometry (millimetres, camera frame: x right, y down, z forward). The depth, colour and IR cameras of the
// virtual device share one optical centre, so depth-to-colour registration changes no pixel.
//  - a wall tilted away towards the bottom: z = Z0 + kWallSlope * y, with Z0 = 2500 + 2 * (index % 250);
//  - a sphere of radius 350 centred at (-300 + 4 * (index % 150), 100, 1500);
//  - the leftmost width/32 columns have no measurement (depth 0), like a projector shadow.
// Both move with the frame index, so every frame of a short recording is distinct.
//
// Pixels: a w x h mode with horizontal / vertical fields of view hfov / vfov (radians) is a pinhole with
// fx = (w / 2) / tan(hfov / 2), fy = (h / 2) / tan(vfov / 2) and the principal point at the image centre,
// cx = (w - 1) / 2, cy = (h - 1) / 2 (pixel centres at integer coordinates, OpenCV's convention). The
// backend's FOV intrinsics use the same convention.
//
// Colour is constant over horizontal pixel pairs (it is evaluated at the even column of each pair), so the
// 4:2:2 modes lose nothing to chroma subsampling; only the RGB -> YUV -> RGB rounding remains.
#include <cmath>
#include <cstdint>

namespace stereorig::vcam {

constexpr double kPi = 3.14159265358979323846;
// Fields of view the virtual camera reports unless the FOV properties are changed (an Xtion's, roughly),
// rounded to float: OpenNI2's FOV properties are floats, and the scene must use exactly what is reported.
constexpr double kDefaultHfov = static_cast<float>(58.0 * kPi / 180.0);
constexpr double kDefaultVfov = static_cast<float>(45.0 * kPi / 180.0);
constexpr double kWallSlope = 0.25;
constexpr double kSphereRadius = 350.0;

struct View {
  View(int w, int h, double horizontal_fov = kDefaultHfov, double vertical_fov = kDefaultVfov)
      : width(w),
        height(h),
        hfov(horizontal_fov),
        vfov(vertical_fov),
        fx((w / 2.0) / std::tan(horizontal_fov / 2.0)),
        fy((h / 2.0) / std::tan(vertical_fov / 2.0)) {}
  int width;  // the full mode's resolution (before cropping)
  int height;
  double hfov;
  double vfov;
  double fx;  // the pinhole of the fields of view (see the top of this file)
  double fy;
};

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

// Frame period in microseconds for a frame rate; the virtual camera's timestamps are index * period.
inline std::uint64_t PeriodMicroseconds(int fps) { return (2000000ull / fps + 1) / 2; }  // 30 -> 33333

// Distance along z (mm) of the first surface seen by pixel (u, v) of the full, unmirrored image, or 0 for
// no measurement. `sphere` (optional) tells whether the sphere was hit.
inline double DepthMm(const View& view, int u, int v, std::int64_t index, bool* sphere = nullptr) {
  if (sphere) *sphere = false;
  if (u < view.width / 32) return 0.0;
  const double x = (u - (view.width - 1) / 2.0) / view.fx;
  const double y = (v - (view.height - 1) / 2.0) / view.fy;
  const double z0 = 2500.0 + 2.0 * static_cast<double>(index % 250);
  double z = z0 / (1.0 - kWallSlope * y);  // ray t * (x, y, 1) meets z = z0 + slope * y
  const double cx = -300.0 + 4.0 * static_cast<double>(index % 150), cy = 100.0, cz = 1500.0;
  const double a = x * x + y * y + 1.0;
  const double b = -2.0 * (x * cx + y * cy + cz);
  const double c = cx * cx + cy * cy + cz * cz - kSphereRadius * kSphereRadius;
  const double disc = b * b - 4.0 * a * c;
  if (disc >= 0.0) {
    const double t = (-b - std::sqrt(disc)) / (2.0 * a);
    if (t > 0.0 && t < z) {
      z = t;
      if (sphere) *sphere = true;
    }
  }
  return z;
}

// Depth pixel values of the two OpenNI2 depth formats.
inline std::uint16_t Depth1mm(const View& view, int u, int v, std::int64_t index) {
  return static_cast<std::uint16_t>(std::llround(DepthMm(view, u, v, index)));
}
inline std::uint16_t Depth100um(const View& view, int u, int v, std::int64_t index) {
  return static_cast<std::uint16_t>(std::llround(DepthMm(view, u, v, index) * 10.0));
}

// Colour of pixel (u, v) of the full, unmirrored image: a shaded red sphere in front of a wall with
// gradients and a 32-pixel checkerboard in blue.
inline Rgb Color(const View& view, int u, int v, std::int64_t index) {
  const int ue = u & ~1;
  bool sphere = false;
  const double z = DepthMm(view, ue, v, index, &sphere);
  Rgb out;
  if (sphere) {
    out.r = static_cast<std::uint8_t>(140 + static_cast<int>(std::lround(z)) % 100);
    out.g = static_cast<std::uint8_t>(40 + (index % 50));
    out.b = 30;
  } else {
    out.r = static_cast<std::uint8_t>((ue * 2 + index) & 255);
    out.g = static_cast<std::uint8_t>((v * 3) & 255);
    out.b = static_cast<std::uint8_t>(((ue / 32 + v / 32) % 2) ? 200 : 60);
  }
  return out;
}

// BT.601 full-range RGB -> YUV, rounded: what the virtual camera puts in its YUV422 (UYVY) frames.
inline void RgbToYuv(const Rgb& c, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v) {
  const auto clamp = [](double x) {
    const long r = std::lround(x);
    return static_cast<std::uint8_t>(r < 0 ? 0 : (r > 255 ? 255 : r));
  };
  const double yf = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
  *y = clamp(yf);
  *u = clamp(128.0 + (c.b - yf) * 0.564);
  *v = clamp(128.0 + (c.r - yf) * 0.713);
}

// IR (GRAY16, 10 significant bits): a fixed speckle pattern, brighter on the sphere.
inline std::uint16_t Ir(const View& view, int u, int v, std::int64_t index) {
  bool sphere = false;
  DepthMm(view, u, v, index, &sphere);
  const std::uint32_t h = (static_cast<std::uint32_t>(u) * 73856093u) ^ (static_cast<std::uint32_t>(v) * 19349663u);
  return static_cast<std::uint16_t>((sphere ? 600 : 100) + (h >> 7) % 300 + (index % 7));
}

}  // namespace stereorig::vcam
