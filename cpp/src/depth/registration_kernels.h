#pragma once
// The SIMD half of colour-to-depth registration (Highway, dispatched at run time): the bilinear colour of every
// depth sample that lies inside a surface, i.e. whose four colour pixels around its projection are in the
// image and all show the sample's surface (z-buffer depth within tolerance * Z). That is nearly every sample;
// the rest (edges, occlusions, the image border, the vector tail) are listed for the scalar general path in
// registration.cpp, which gives the same bytes for the samples it shares with this one.
//
// The arithmetic is integer bilinear interpolation at 1/16 pixel, exact on every target, so every CPU gives
// the same bytes:
//   x0 = floor(u), y0 = floor(v), iu = trunc(16 (u - x0) + 0.5), iv = trunc(16 (v - y0) + 0.5)  (in [0, 16]),
//   out_c = (((16 - iu) p00_c + iu p01_c) (16 - iv) + ((16 - iu) p10_c + iu p11_c) iv + 128) >> 8.
// (16 (u - x0) is exact, so the one float rounding is the same with or without fused multiply-adds.)
#include <cstddef>
#include <cstdint>

namespace stereorig::depth_kernels {

struct SurfaceSamples {
  const float* u = nullptr;  // colour pixel of each depth sample
  const float* v = nullptr;
  const float* z = nullptr;  // its colour-frame Z; not > 0 (NaN): no sample
  std::size_t count = 0;
  const float* zbuf = nullptr;  // colour-size z-buffer, rows `width` floats apart (INF or NaN: nothing landed)
  int width = 0, height = 0;
  float tolerance = 0.0f;               // a colour pixel shows the surface when |zbuf - Z| <= tolerance * Z
  const std::uint8_t* color = nullptr;  // width x height, `channels` (1, 3 or 4) interleaved bytes per pixel
  std::size_t stride = 0;               // bytes between colour rows
  int channels = 3;
};

// Writes every byte of out (count * channels) and of valid (count; may be null): the colour and 1 for each
// sample inside a surface, 0 for every other, and appends to `rest` (room for count) the index of every other
// sample with Z > 0. Returns how many went to `rest`; `*assigned` is the number of samples coloured here.
// Images too small for the vectors, or too large for 32-bit offsets, leave every sample to `rest`.
std::size_t SampleSurfaceColors(const SurfaceSamples& s, std::uint8_t* out, std::uint8_t* valid, std::uint32_t* rest,
                                std::size_t* assigned);

// The Highway target SampleSurfaceColors runs on now (HWY_SCALAR: every sample goes to the general path).
std::int64_t SampleSurfaceColorsTarget();

}  // namespace stereorig::depth_kernels
