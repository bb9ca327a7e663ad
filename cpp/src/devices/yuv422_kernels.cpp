// 4:2:2 to RGB888 kernels, compiled once per Highway target (foreach_target re-includes this file). Lanes run
// over pixel pairs: one 32-bit lane per pair and colour in the arithmetic, so 16.16 fixed point is exact.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "devices/yuv422_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>

#include "devices/yuv422_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace stereorig::devices {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void Rows(const std::uint8_t* src, std::size_t src_stride, int width, int row_begin, int row_end, bool uyvy,
          const Yuv422Coefficients& k, std::uint8_t* dst, std::size_t dst_stride) {
#if HWY_TARGET != HWY_SCALAR           // one-lane vectors cannot pack two pixels: the scalar target runs the tail loop
  const hn::ScalableTag<int32_t> d32;  // one lane per pixel pair
  const hn::Rebind<uint8_t, decltype(d32)> d8q;      // the pair's bytes, one per lane
  const hn::Rebind<uint16_t, decltype(d32)> d16;     // clamped channel of the pair's even / odd pixel
  const hn::Repartition<uint8_t, decltype(d16)> d8;  // a channel of 2 * lanes consecutive pixels
  const int n = static_cast<int>(hn::Lanes(d32));
  const auto bias = hn::Set(d32, 128), yoff = hn::Set(d32, k.y_offset), round = hn::Set(d32, 32768);
  const auto yscale = hn::Set(d32, k.y_scale), rv = hn::Set(d32, k.rv), gu = hn::Set(d32, -k.gu),
             gv = hn::Set(d32, -k.gv), bu = hn::Set(d32, k.bu);
  const auto zero = hn::Zero(d32), top = hn::Set(d32, 255);
#endif
  const int pairs = width / 2;
  for (int r = row_begin; r < row_end; ++r) {
    const std::uint8_t* s = src + static_cast<std::size_t>(r) * src_stride;
    std::uint8_t* o = dst + static_cast<std::size_t>(r) * dst_stride;
    int p = 0;
#if HWY_TARGET != HWY_SCALAR
    for (; p + n <= pairs; p += n) {
      hn::Vec<decltype(d8q)> b0, b1, b2, b3;
      hn::LoadInterleaved4(d8q, s + 4 * p, b0, b1, b2, b3);
      const auto y0 = hn::PromoteTo(d32, uyvy ? b1 : b0), u = hn::PromoteTo(d32, uyvy ? b0 : b1);
      const auto y1 = hn::PromoteTo(d32, uyvy ? b3 : b2), v = hn::PromoteTo(d32, uyvy ? b2 : b3);
      const auto e = hn::Sub(v, bias), d = hn::Sub(u, bias);
      const auto dr = hn::Mul(rv, e), dg = hn::Add(hn::Mul(gu, d), hn::Mul(gv, e)), db = hn::Mul(bu, d);
      const auto l0 = hn::Add(hn::Mul(yscale, hn::Sub(y0, yoff)), round);
      const auto l1 = hn::Add(hn::Mul(yscale, hn::Sub(y1, yoff)), round);
      // Clamp each channel, then pack the even pixel in the low byte of a 16-bit lane and the odd one in
      // the high byte: read as bytes, that is the channel in pixel order.
      auto channel = [&](const hn::Vec<decltype(d32)>& c) {
        const auto even = hn::DemoteTo(d16, hn::Min(hn::Max(hn::ShiftRight<16>(hn::Add(l0, c)), zero), top));
        const auto odd = hn::DemoteTo(d16, hn::Min(hn::Max(hn::ShiftRight<16>(hn::Add(l1, c)), zero), top));
        return hn::BitCast(d8, hn::Or(even, hn::ShiftLeft<8>(odd)));
      };
      hn::StoreInterleaved3(channel(dr), channel(dg), channel(db), d8, o + 6 * p);
    }
#endif
    const int iy0 = uyvy ? 1 : 0, iu = uyvy ? 0 : 1, iy1 = uyvy ? 3 : 2, iv = uyvy ? 2 : 3;
    for (; p < pairs; ++p) {  // the same arithmetic, one pair at a time
      const std::uint8_t* q = s + 4 * p;
      const int e = q[iv] - 128, d = q[iu] - 128;
      const int dr = k.rv * e, dg = -k.gu * d - k.gv * e, db = k.bu * d;
      for (int i = 0; i < 2; ++i) {
        const int l = k.y_scale * (q[i ? iy1 : iy0] - k.y_offset) + 32768;
        std::uint8_t* px = o + 6 * p + 3 * i;
        px[0] = static_cast<std::uint8_t>(std::clamp((l + dr) >> 16, 0, 255));
        px[1] = static_cast<std::uint8_t>(std::clamp((l + dg) >> 16, 0, 255));
        px[2] = static_cast<std::uint8_t>(std::clamp((l + db) >> 16, 0, 255));
      }
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace stereorig::devices
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stereorig::devices {
HWY_EXPORT(Rows);

void Yuv422ToRgbRows(const std::uint8_t* src, std::size_t src_stride, int width, int row_begin, int row_end, bool uyvy,
                     const Yuv422Coefficients& k, std::uint8_t* dst, std::size_t dst_stride) {
  HWY_DYNAMIC_DISPATCH(Rows)(src, src_stride, width, row_begin, row_end, uyvy, k, dst, dst_stride);
}

}  // namespace stereorig::devices
#endif  // HWY_ONCE
