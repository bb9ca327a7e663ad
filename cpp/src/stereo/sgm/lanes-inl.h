// Lane helpers the stereo kernels share (sgm/kernels.cpp, block_kernels.cpp): horizontal minima, one-lane
// slides across a vector pair, and the pieces of the row winner-take-all (left pixels, and right pixels built
// while the left ones go by). Highway's per-target header pattern: each kernel file includes it once per target.
#if defined(STEREORIG_STEREO_SGM_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef STEREORIG_STEREO_SGM_LANES_INL_H_
#undef STEREORIG_STEREO_SGM_LANES_INL_H_
#else
#define STEREORIG_STEREO_SGM_LANES_INL_H_
#endif

#include <hwy/highway.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "stereo/sgm/kernels.h"

HWY_BEFORE_NAMESPACE();
namespace stereorig::sgm {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Min of all u16 lanes: halve down to 128 bits, then one horizontal min (phminposuw on x86).
template <class D, class V>
HWY_INLINE uint16_t MinLane(D d, V v) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  const hn::Half<D> dh;
  const hn::Half<decltype(dh)> dq;
  const auto v256 = hn::Min(hn::LowerHalf(dh, v), hn::UpperHalf(dh, v));
  const auto v128 = hn::Min(hn::LowerHalf(dq, v256), hn::UpperHalf(dq, v256));
  return hn::GetLane(hn::MinOfLanes(dq, v128));
#elif HWY_TARGET == HWY_AVX2
  const hn::Half<D> dh;
  return hn::GetLane(hn::MinOfLanes(dh, hn::Min(hn::LowerHalf(dh, v), hn::UpperHalf(dh, v))));
#else
  return hn::GetLane(hn::MinOfLanes(d, v));
#endif
}

// Portable slides by one lane for targets without a hand-written version: 128-bit vectors (SSE, NEON, emu128)
// shift bytes across the pair; wider or scalable ones (SVE, RVV) go through memory, since their byte shifts
// stay inside 128-bit blocks.
template <class D, class V>
HWY_INLINE V SlideUpGeneric(D d, V lower, V cur) {
  using T = hn::TFromD<D>;
  const size_t n = hn::Lanes(d);
#if HWY_TARGET != HWY_SCALAR
  if (n * sizeof(T) == 16) return hn::CombineShiftRightBytes<16 - sizeof(T)>(d, cur, lower);
#endif
  alignas(64) T buf[2 * HWY_LANES(T)];
  hn::StoreU(lower, d, buf);
  hn::StoreU(cur, d, buf + n);
  return hn::LoadU(d, buf + n - 1);
}

template <class D, class V>
HWY_INLINE V SlideDownGeneric(D d, V cur, V upper) {
  using T = hn::TFromD<D>;
  const size_t n = hn::Lanes(d);
#if HWY_TARGET != HWY_SCALAR
  if (n * sizeof(T) == 16) return hn::CombineShiftRightBytes<sizeof(T)>(d, upper, cur);
#endif
  alignas(64) T buf[2 * HWY_LANES(T)];
  hn::StoreU(cur, d, buf);
  hn::StoreU(upper, d, buf + n);
  return hn::LoadU(d, buf + 1);
}

// The lanes of `cur` moved up by one, lane 0 taken from the last lane of `lower` (d - 1 neighbours), and down
// by one with the last lane from lane 0 of `upper` (d + 1 neighbours): computed in registers, because the
// horizontal path reads the costs it stored one pixel earlier and an unaligned reload of a fresh store stalls.
// For 16-bit and 8-bit lanes: cross-block byte shifts by alignr on x86.
template <class D, class V>
HWY_INLINE V SlideUp1(D d, V lower, V cur) {
  constexpr int kShift = 16 - static_cast<int>(sizeof(hn::TFromD<D>));
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  (void)d;
  // Two single-uop shuffles (a two-table word permute is three uops on current cores).
  const __m512i t = _mm512_alignr_epi32(cur.raw, lower.raw, 12);  // each 128-bit block: the one before it
  return V{_mm512_alignr_epi8(cur.raw, t, kShift)};
#elif HWY_TARGET == HWY_AVX2
  (void)d;
  const __m256i t = _mm256_permute2x128_si256(lower.raw, cur.raw, 0x21);
  return V{_mm256_alignr_epi8(cur.raw, t, kShift)};
#else
  (void)kShift;
  return SlideUpGeneric(d, lower, cur);
#endif
}

template <class D, class V>
HWY_INLINE V SlideDown1(D d, V cur, V upper) {
  constexpr int kShift = static_cast<int>(sizeof(hn::TFromD<D>));
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  (void)d;
  const __m512i t = _mm512_alignr_epi32(upper.raw, cur.raw, 4);  // each 128-bit block: the one after it
  return V{_mm512_alignr_epi8(t, cur.raw, kShift)};
#elif HWY_TARGET == HWY_AVX2
  (void)d;
  const __m256i t = _mm256_permute2x128_si256(cur.raw, upper.raw, 0x21);
  return V{_mm256_alignr_epi8(t, cur.raw, kShift)};
#else
  (void)kShift;
  return SlideDownGeneric(d, cur, upper);
#endif
}

// ---- Row winner-take-all ----
// Disparity indices of pixel x that stay possible (0 <= x - min_disp - i <= width - 1): [lo, hi], or none.
struct PossibleRange {
  int lo, hi;
  bool none;
};
HWY_INLINE PossibleRange PossibleAt(int x, int min_disp, int d, int width, int dp) {
  PossibleRange r{std::max(0, x - min_disp - (width - 1)), std::min(d - 1, x - min_disp), false};
  if (r.hi < r.lo) r = PossibleRange{dp, 0, true};
  return r;
}

// Chunk i of a pixel's costs with the impossible indices set to kInf (only chunks reaching outside [lo, hi]
// need the mask). iota: 0, 1, 2, ... per lane.
template <class D, class V>
HWY_INLINE V MaskImpossible(D d16, V v, int i, const PossibleRange& r, V iota) {
  if (i >= r.lo && i + static_cast<int>(hn::Lanes(d16)) - 1 <= r.hi) return v;
  const V idx = hn::Add(iota, hn::Set(d16, static_cast<uint16_t>(i)));
  const auto out = hn::Or(hn::Lt(idx, hn::Set(d16, static_cast<uint16_t>(r.lo))),
                          hn::Gt(idx, hn::Set(d16, static_cast<uint16_t>(r.hi))));
  return hn::IfThenElse(out, hn::Set(d16, kInf), v);
}

// The left pixel's winner from its dp masked costs t (64-byte aligned) and their minimum vmin: the smallest
// index of the lowest cost, its neighbours' costs, and the lowest cost at |i - best| > 1.
template <class D, class V>
HWY_INLINE void LeftWinner(D d16, const uint16_t* t, V vmin, const PossibleRange& r, int d, int dp, V iota,
                           WtaPixel* o) {
  if (r.none) {
    *o = WtaPixel{-1, kInf, kInf, kInf, kInf};
    return;
  }
  const int n16 = static_cast<int>(hn::Lanes(d16));
  const uint16_t m = MinLane(d16, vmin);
  int best = r.lo;
  const V vm = hn::Set(d16, m);
  for (int i = 0; i < dp; i += n16) {
    const intptr_t k = hn::FindFirstTrue(d16, hn::Eq(hn::LoadU(d16, t + i), vm));
    if (k >= 0) {
      best = i + static_cast<int>(k);
      break;
    }
  }
  o->best = static_cast<int16_t>(best);
  o->cost = m;
  o->before = best > 0 ? t[best - 1] : kInf;
  o->after = best + 1 < d ? t[best + 1] : kInf;
  // Masked in registers; only the chunks that hold best - 1 .. best + 1 need the mask.
  const int b0 = std::max(0, best - 1), b1 = best + 1;
  const V vb0 = hn::Set(d16, static_cast<uint16_t>(b0));
  const V vb1 = hn::Set(d16, static_cast<uint16_t>(b1));
  V vsec = hn::Set(d16, kInf);
  for (int i = 0; i < dp; i += n16) {
    const V c = hn::LoadU(d16, t + i);
    if (i > b1 || i + n16 - 1 < b0) {
      vsec = hn::Min(vsec, c);
      continue;
    }
    const V idx = hn::Add(iota, hn::Set(d16, static_cast<uint16_t>(i)));
    const auto near = hn::And(hn::Not(hn::Lt(idx, vb0)), hn::Not(hn::Gt(idx, vb1)));
    vsec = hn::Min(vsec, hn::IfThenElse(near, hn::Set(d16, kInf), c));
  }
  o->second = MinLane(d16, vsec);
}

// Right pixels' winner-take-all, built while the left pixels x = 0, 1, ... go by. Index q = i - x + width - 1
// holds the lowest cost (rcost) and its disparity index (ridx) of the right pixel xr = x - min_disp - i =
// width - 1 - q - min_disp. Pixel x updates q in [W-1-x, W-1-x+dp): that window lives in wcost / widx and
// slides down one entry per pixel in registers; the entry leaving it is final. (Updating in place would reload
// each fresh store one lane off: a store-forward stall.) A right pixel's candidates come in increasing index,
// so a strict "less" keeps the smallest index on ties. 16-bit costs and indices: twice the lanes of packing
// them into 32 bits. Plain pointers only: Highway vectors cannot be struct members on every target.
struct RightWta {
  uint16_t *wcost, *widx, *rcost, *ridx;
  int width, dp;
};
// window: 2 * dp entries (64-byte aligned), scratch: width + dp 32-bit entries.
template <class D>
HWY_INLINE RightWta StartRightWta(D d16, uint16_t* window, uint32_t* scratch, int width, int dp) {
  const size_t nq = static_cast<size_t>(width) + dp;
  RightWta r{window, window + dp, reinterpret_cast<uint16_t*>(scratch), nullptr, width, dp};
  r.ridx = r.rcost + nq;
  for (int i = 0; i < dp; i += static_cast<int>(hn::Lanes(d16))) {
    hn::StoreU(hn::Set(d16, kInf), d16, r.wcost + i);
    hn::StoreU(hn::Zero(d16), d16, r.widx + i);
  }
  r.rcost[nq - 1] = kInf;  // the one entry no window reaches
  return r;
}
// Chunk i of left pixel x's masked costs v. lower_c / lower_i carry the previous chunk's window entries
// (start each pixel with kInf / 0).
template <class D, class V>
HWY_INLINE void RightWtaChunk(D d16, const RightWta& r, int x, int i, V v, V iota, V& lower_c, V& lower_i) {
  const V cur_c = hn::LoadU(d16, r.wcost + i), cur_i = hn::LoadU(d16, r.widx + i);
  const V slid_c = x > 0 ? SlideUp1(d16, lower_c, cur_c) : cur_c;  // pixel x's window starts one entry lower
  const V slid_i = x > 0 ? SlideUp1(d16, lower_i, cur_i) : cur_i;
  lower_c = cur_c;
  lower_i = cur_i;
  const auto better = hn::Lt(v, slid_c);
  hn::StoreU(hn::IfThenElse(better, v, slid_c), d16, r.wcost + i);
  hn::StoreU(hn::IfThenElse(better, hn::Add(iota, hn::Set(d16, static_cast<uint16_t>(i))), slid_i), d16, r.widx + i);
}
// After pixel x's last chunk: the entry that left the window (old top lane, now the top lane of lower_*) is
// final. The whole chunk is stored so that lane lands at W-1-x+dp; the lanes below it are rewritten later.
template <class D, class V>
HWY_INLINE void RightWtaRetire(D d16, const RightWta& r, int x, V lower_c, V lower_i) {
  if (x == 0) return;
  const int n16 = static_cast<int>(hn::Lanes(d16));
  hn::StoreU(lower_c, d16, r.rcost + (r.width - 1 - x + r.dp) - (n16 - 1));
  hn::StoreU(lower_i, d16, r.ridx + (r.width - 1 - x + r.dp) - (n16 - 1));
}
// After the row's last pixel: the best disparity index of every right pixel (-1 if none).
HWY_INLINE void FinishRightWta(const RightWta& r, int min_disp, int16_t* right_best) {
  const size_t nq = static_cast<size_t>(r.width) + r.dp;
  std::copy(r.wcost, r.wcost + r.dp, r.rcost);  // the last window: q in [0, dp)
  std::copy(r.widx, r.widx + r.dp, r.ridx);
  for (int xr = 0; xr < r.width; ++xr) {
    const long qi = static_cast<long>(r.width) - 1 - xr - min_disp;
    int16_t best = -1;
    if (qi >= 0 && qi < static_cast<long>(nq) && r.rcost[qi] != kInf) best = static_cast<int16_t>(r.ridx[qi]);
    right_best[xr] = best;
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace stereorig::sgm
HWY_AFTER_NAMESPACE();

#endif  // include guard (per target)
