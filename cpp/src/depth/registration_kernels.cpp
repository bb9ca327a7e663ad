// Colour-to-depth sampling kernels, compiled once per Highway target (foreach_target re-includes this file).
// One float lane per depth sample; the z-buffer and the colour bytes are read two pixels at a time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "depth/registration_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cstring>

#include "depth/registration_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace stereorig::depth_kernels {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

#if HWY_TARGET != HWY_SCALAR  // one-lane vectors gain nothing: the scalar target leaves all to the general path
// The random reads are the cost here. A pixel and its right neighbour come in one 8-byte read: their z-buffer
// floats, or their colour bytes (3 + 3 or 4 + 4 of the 8; grey reads 4). The reads are scalar loads: on the
// AMD Zen 3 we measure on, the AVX2 gather instructions made colour-to-depth 25 % slower (6.6 against 5.3 ms
// a VGA frame). `first` and `second` receive the low and high 32 bits, lane by lane.
template <class DI>
void ReadPairs(DI di, const void* base, const hn::Vec<DI>& byte_offset, hn::Vec<DI>* first, hn::Vec<DI>* second) {
  const hn::Repartition<std::int64_t, DI> d64;
  constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(std::int32_t);
  alignas(HWY_MAX_BYTES) std::int32_t offset[kMax];
  alignas(HWY_MAX_BYTES) std::int64_t pair[kMax];
  hn::Store(byte_offset, di, offset);
  const std::uint8_t* bytes = static_cast<const std::uint8_t*>(base);
  for (std::size_t k = 0; k < hn::Lanes(di); ++k) std::memcpy(&pair[k], bytes + offset[k], 8);
  const auto lo = hn::BitCast(di, hn::Load(d64, pair));
  const auto hi = hn::BitCast(di, hn::Load(d64, pair + hn::Lanes(d64)));
  *first = hn::ConcatEven(di, hi, lo);
  *second = hn::ConcatOdd(di, hi, lo);
}

template <class DI>
hn::Vec<DI> ReadWords(DI di, const std::uint8_t* base, const hn::Vec<DI>& byte_offset) {
  constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(std::int32_t);
  alignas(HWY_MAX_BYTES) std::int32_t offset[kMax], word[kMax];
  hn::Store(byte_offset, di, offset);
  for (std::size_t k = 0; k < hn::Lanes(di); ++k) std::memcpy(&word[k], base + offset[k], 4);
  return hn::Load(di, word);
}

template <int C>
std::size_t Sample(const SurfaceSamples& s, std::uint8_t* out, std::uint8_t* valid, std::uint32_t* rest,
                   std::size_t* assigned) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  using VI = hn::Vec<decltype(di)>;
  const std::size_t n = hn::Lanes(df);
  const auto half = hn::Set(df, 0.5f);
  const auto zero = hn::Zero(df), tol = hn::Set(df, s.tolerance);
  const auto last_x = hn::Set(df, static_cast<float>(s.width - 1)),
             last_y = hn::Set(df, static_cast<float>(s.height - 1));
  const auto width = hn::Set(di, s.width), stride = hn::Set(di, static_cast<std::int32_t>(s.stride));
  const auto channels = hn::Set(di, C), byte = hn::Set(di, 0xFF);
  // Colour reads start at a sample's top-left pixel and its pixel below: 8 bytes each (4 for grey), which must
  // lie in the image.
  const std::int32_t bytes = static_cast<std::int32_t>((s.height - 1) * s.stride + s.width * C);
  const auto reach_end = hn::Set(di, bytes - (C == 1 ? 4 : 8) - static_cast<std::int32_t>(s.stride) + 1);
  const hn::Repartition<std::uint16_t, decltype(di)> d16;  // two 16-bit halves per lane
  const auto sixteen = hn::Set(df, 16.0f);
  const auto sixteen_i = hn::Set(di, 16), even_bytes = hn::Set(di, 0x00FF00FF);
  const auto rounding = hn::Set(d16, std::uint16_t{128});
  const hn::Rebind<std::uint8_t, decltype(di)> d8;         // one byte per lane
  const hn::Repartition<std::uint8_t, decltype(di)> d8x4;  // four bytes per lane
  std::size_t in_rest = 0, coloured = 0;
  // Appends the lanes of `left` (the vector of samples from index i) to the general path's list, from the
  // mask's bits. (Highway 1.0's CompressStore copies a 1 KiB table to the stack on every call.)
  const auto leftovers = [&](const auto& left, std::size_t i) {
    std::uint8_t bits[(HWY_MAX_BYTES / sizeof(float) + 7) / 8] = {};
    hn::StoreMaskBits(di, left, bits);
    for (std::size_t b = 0; b < (n + 7) / 8; ++b) {
      for (unsigned m = bits[b]; m != 0; m &= m - 1) {
        rest[in_rest++] = static_cast<std::uint32_t>(i + 8 * b + static_cast<unsigned>(__builtin_ctz(m)));
      }
    }
  };
  // One vector of samples: inputs at su, sv, sz, outputs at o, val; `i` is the first sample's index.
  const auto block = [&](const float* su, const float* sv, const float* sz, std::uint8_t* o, std::uint8_t* val,
                         std::size_t i) {
    const auto u = hn::LoadU(df, su), v = hn::LoadU(df, sv), z = hn::LoadU(df, sz);
    const auto some = hn::Gt(z, zero);  // false for NaN
    const auto fx0 = hn::Floor(u), fy0 = hn::Floor(v);
    // Both neighbours in the image (a NaN projection fails every test).
    const auto inside = hn::And(hn::And(some, hn::And(hn::Ge(fx0, zero), hn::Ge(fy0, zero))),
                                hn::And(hn::Lt(fx0, last_x), hn::Lt(fy0, last_y)));
    const auto inside_i = hn::RebindMask(di, inside);
    if (hn::AllFalse(di, inside_i)) {  // holes in the depth image, or all outside the colour view: no reads
      std::memset(o, 0, n * C);
      if (val) std::memset(val, 0, n);
      leftovers(hn::RebindMask(di, some), i);
      return;
    }
    const auto x0 = hn::IfThenElseZero(inside_i, hn::ConvertTo(di, fx0));
    const auto y0 = hn::IfThenElseZero(inside_i, hn::ConvertTo(di, fy0));
    const auto at = hn::Add(hn::Mul(y0, width), x0);
    VI z00, z01, z10, z11;
    ReadPairs(di, s.zbuf, hn::ShiftLeft<2>(at), &z00, &z01);
    ReadPairs(di, s.zbuf, hn::ShiftLeft<2>(hn::Add(at, width)), &z10, &z11);
    const auto limit = hn::Mul(tol, z);
    const auto shows = [&](const VI& zbuf_bits) {  // INF, NaN: false
      return hn::Le(hn::Abs(hn::Sub(hn::BitCast(df, zbuf_bits), z)), limit);
    };
    const auto surface = hn::And(hn::And(shows(z00), shows(z01)), hn::And(shows(z10), shows(z11)));
    const auto offset = hn::Add(hn::Mul(y0, stride), hn::Mul(x0, channels));
    const auto readable = hn::And(inside_i, hn::Lt(offset, reach_end));
    const auto fast_i = hn::And(readable, hn::RebindMask(di, surface));
    // The colour reads do not wait for the z-buffer's: lanes whose colour bytes are out of reach read the first
    // pixel, and lanes that turn out occluded are discarded below.
    const auto safe = hn::IfThenElseZero(readable, offset);
    // 1/16-pixel weights: iu = trunc(16 (u - floor u) + 0.5) in [0, 16] (16 fu is exact, so a fused multiply-add
    // rounds alike), horizontal (16 - iu, iu), vertical (16 - iv, iv).
    const auto iu = hn::ConvertTo(di, hn::Add(hn::Mul(hn::Sub(u, fx0), sixteen), half));
    const auto iv = hn::ConvertTo(di, hn::Add(hn::Mul(hn::Sub(v, fy0), sixteen), half));
    // The four pixels' bytes, channel c at bits 8c: top left, top right, bottom left, bottom right.
    VI tl, tr, bl, br;
    if constexpr (C == 1) {  // one 4-byte word holds both pixels of a row
      tl = ReadWords(di, s.color, safe), tr = hn::ShiftRight<8>(tl);
      bl = ReadWords(di, s.color, hn::Add(safe, stride)), br = hn::ShiftRight<8>(bl);
    } else {  // the low and high 32 bits of the 8 bytes at the pixel; RGB's right pixel straddles them
      VI lo, hi;
      ReadPairs(di, s.color, safe, &lo, &hi);
      tl = lo, tr = C == 4 ? hi : hn::Or(hn::And(hn::ShiftRight<24>(lo), byte), hn::ShiftLeft<8>(hi));
      ReadPairs(di, s.color, hn::Add(safe, stride), &lo, &hi);
      bl = lo, br = C == 4 ? hi : hn::Or(hn::And(hn::ShiftRight<24>(lo), byte), hn::ShiftLeft<8>(hi));
    }
    // Two channels per 32-bit lane, one in each 16-bit half (bytes 0 and 2, then 1 and 3): the products stay
    // below 2^16 (255 * 16 * 16 + 128), so 16-bit multiplies give every channel exactly.
    const auto both = [&](const VI& w) { return hn::BitCast(d16, hn::Or(w, hn::ShiftLeft<16>(w))); };
    const auto wx0 = both(hn::Sub(sixteen_i, iu)), wx1 = both(iu), wy0 = both(hn::Sub(sixteen_i, iv)), wy1 = both(iv);
    const auto blend = [&](const VI& a, const VI& b, const VI& c, const VI& d) {
      const auto top = hn::Add(hn::Mul(hn::BitCast(d16, hn::And(a, even_bytes)), wx0),
                               hn::Mul(hn::BitCast(d16, hn::And(b, even_bytes)), wx1));
      const auto bottom = hn::Add(hn::Mul(hn::BitCast(d16, hn::And(c, even_bytes)), wx0),
                                  hn::Mul(hn::BitCast(d16, hn::And(d, even_bytes)), wx1));
      return hn::BitCast(di, hn::ShiftRight<8>(hn::Add(hn::Add(hn::Mul(top, wy0), hn::Mul(bottom, wy1)), rounding)));
    };
    VI value = blend(tl, tr, bl, br);  // channels 0 and 2
    if constexpr (C == 1) {
      value = hn::And(value, byte);
    } else {  // channels 1 and 3, into bytes 1 and 3
      value = hn::Or(value, hn::ShiftLeft<8>(blend(hn::ShiftRight<8>(tl), hn::ShiftRight<8>(tr), hn::ShiftRight<8>(bl),
                                                   hn::ShiftRight<8>(br))));
    }
    // 0 in lanes not coloured here: every output byte is written, so nothing needs clearing first.
    value = hn::IfThenElseZero(fast_i, value);
    if constexpr (C == 1) {
      hn::StoreU(hn::DemoteTo(d8, value), d8, o);
    } else if constexpr (C == 3) {
      // Each lane's R G B x as one word, stored 3 bytes apart: the 4th byte lands on the next pixel's R, which
      // the next store rewrites; the last lane copies 3 bytes. (Highway 1.0's StoreInterleaved3 of partial
      // vectors goes through a memcpy that costs more than the rest of the loop.)
      alignas(HWY_MAX_BYTES) std::int32_t packed[HWY_MAX_BYTES / sizeof(std::int32_t)];
      hn::Store(value, di, packed);
      for (std::size_t k = 0; k + 1 < n; ++k) std::memcpy(o + 3 * k, packed + k, 4);
      std::memcpy(o + 3 * (n - 1), packed + n - 1, 3);
    } else {
      hn::StoreU(hn::BitCast(d8x4, value), d8x4, o);
    }
    if (val) hn::StoreU(hn::DemoteTo(d8, hn::IfThenElseZero(fast_i, hn::Set(di, 1))), d8, val);
    coloured += hn::CountTrue(di, fast_i);
    leftovers(hn::AndNot(fast_i, hn::RebindMask(di, some)), i);
  };
  std::size_t i = 0;
  for (; i + n <= s.count; i += n) block(s.u + i, s.v + i, s.z + i, out + i * C, valid ? valid + i : nullptr, i);
  if (i < s.count) {  // the tail, through a vector padded with no-samples
    constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(float);
    alignas(HWY_MAX_BYTES) float tu[kMax] = {}, tv[kMax] = {}, tz[kMax];
    std::uint8_t to[kMax * 4], tval[kMax];
    const std::size_t left = s.count - i;
    std::fill_n(tz, kMax, 0.0f);
    std::copy_n(s.u + i, left, tu), std::copy_n(s.v + i, left, tv), std::copy_n(s.z + i, left, tz);
    block(tu, tv, tz, to, tval, i);
    std::copy_n(to, left * C, out + i * C);
    if (valid) std::copy_n(tval, left, valid + i);
  }
  *assigned = coloured;
  return in_rest;
}
#endif

std::size_t SampleAll(const SurfaceSamples& s, std::uint8_t* out, std::uint8_t* valid, std::uint32_t* rest,
                      std::size_t* assigned) {
#if HWY_TARGET != HWY_SCALAR
  // Lanes outside the image read the z-buffer's first 2 x 2 pixels and the colour bytes at the start of the
  // first two rows, so the vector path needs that many.
  const std::size_t bytes = (static_cast<std::size_t>(s.height) - 1) * s.stride +
                            static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.channels);
  const std::size_t reach = s.channels == 1 ? 4 : 8;
  // Colour and z-buffer bytes are addressed with 32-bit offsets.
  const bool addressable =
      bytes < (std::size_t{1} << 31) &&
      static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) < (std::size_t{1} << 29);
  if (s.width >= 2 && s.height >= 2 && bytes >= s.stride + reach && addressable) switch (s.channels) {
      case 1: return Sample<1>(s, out, valid, rest, assigned);
      case 3: return Sample<3>(s, out, valid, rest, assigned);
      case 4: return Sample<4>(s, out, valid, rest, assigned);
      default: break;
    }
#endif
  std::size_t in_rest = 0;
  std::fill_n(out, s.count * static_cast<std::size_t>(s.channels), std::uint8_t{0});
  if (valid) std::fill_n(valid, s.count, std::uint8_t{0});
  for (std::size_t i = 0; i < s.count; ++i) {
    if (s.z[i] > 0.0f) rest[in_rest++] = static_cast<std::uint32_t>(i);
  }
  *assigned = 0;
  return in_rest;
}

std::int64_t Target() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace stereorig::depth_kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stereorig::depth_kernels {
HWY_EXPORT(SampleAll);
HWY_EXPORT(Target);

std::int64_t SampleSurfaceColorsTarget() { return HWY_DYNAMIC_DISPATCH(Target)(); }

std::size_t SampleSurfaceColors(const SurfaceSamples& s, std::uint8_t* out, std::uint8_t* valid, std::uint32_t* rest,
                                std::size_t* assigned) {
  return HWY_DYNAMIC_DISPATCH(SampleAll)(s, out, valid, rest, assigned);
}

}  // namespace stereorig::depth_kernels
#endif  // HWY_ONCE
