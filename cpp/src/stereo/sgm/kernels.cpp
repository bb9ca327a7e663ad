// SIMD kernels of the stereo matchers, compiled once per Highway target (foreach_target re-includes this
// file). Lanes run over disparities: a pixel's dp costs are contiguous.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "stereo/sgm/kernels.cpp"
// Every x86 level from SSSE3 to AVX-512 (VNNI/BITALG) plus the portable emu128 path.
#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#ifndef HWY_WANT_AVX3_DL
#define HWY_WANT_AVX3_DL  // AVX-512 VNNI/BITALG/VPOPCNTDQ: native byte popcount for the census costs
#endif
#include <hwy/cache_control.h>
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cstring>

#include "stereo/sgm/kernels.h"
#include "stereo/sgm/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace stereorig::sgm {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void CensusRow(const uint16_t* const* rows, int width, int win_w, int win_h, uint8_t* const* planes) {
  const hn::ScalableTag<uint16_t> d16;
  const hn::Rebind<uint8_t, decltype(d16)> d8;
  const hn::RebindToSigned<decltype(d16)> di16;
  const int n = static_cast<int>(hn::Lanes(d16));
  const int rx = win_w / 2, ry = win_h / 2;
  const int nbits = win_w * win_h - 1;
  const int nplanes = (nbits + 7) / 8;
  const auto one = hn::Set(d16, 1);
  for (int x = 0; x < width; x += n) {
    const auto centre = hn::LoadU(d16, rows[ry] + x);
    int bit = 0;
    for (int p = 0; p < nplanes; ++p) {
      auto acc = hn::Zero(d16);
      for (int b = 0; b < 8; ++b, ++bit) {
        acc = hn::Add(acc, acc);
        if (bit >= nbits) continue;
        int k = bit >= (ry * win_w + rx) ? bit + 1 : bit;  // skip the centre
        const auto nb = hn::LoadU(d16, rows[k / win_w] + x + (k % win_w) - rx);
        acc = hn::Or(acc, hn::IfThenElseZero(hn::Lt(nb, centre), one));
      }
      hn::StoreU(hn::DemoteTo(d8, hn::BitCast(di16, acc)), d8, planes[p] + x);
    }
  }
}

// CensusRow on 8-bit grey rows: the same bits when the grey values fit in 8 bits, with twice the lanes.
void CensusRow8(const uint8_t* const* rows, int width, int win_w, int win_h, uint8_t* const* planes) {
  const hn::ScalableTag<uint8_t> d8;
  const int n = static_cast<int>(hn::Lanes(d8));
  const int rx = win_w / 2, ry = win_h / 2;
  const int nbits = win_w * win_h - 1;
  const int nplanes = (nbits + 7) / 8;
  const auto one = hn::Set(d8, 1);
  for (int x = 0; x < width; x += n) {
    const auto centre = hn::LoadU(d8, rows[ry] + x);
    int bit = 0;
    for (int p = 0; p < nplanes; ++p) {
      auto acc = hn::Zero(d8);
      for (int b = 0; b < 8; ++b, ++bit) {
        acc = hn::Add(acc, acc);
        if (bit >= nbits) continue;
        int k = bit >= (ry * win_w + rx) ? bit + 1 : bit;  // skip the centre
        const auto nb = hn::LoadU(d8, rows[k / win_w] + x + (k % win_w) - rx);
        acc = hn::Or(acc, hn::IfThenElseZero(hn::Lt(nb, centre), one));
      }
      hn::StoreU(acc, d8, planes[p] + x);
    }
  }
}

void CostRow(const uint8_t* const* left, const uint8_t* const* rrev, int nplanes, int width, int min_disp, int d,
             int dp, uint8_t invalid_cost, uint8_t* cost) {
  const hn::ScalableTag<uint8_t> d8;
  const int n = static_cast<int>(hn::Lanes(d8));
  for (int x = 0; x < width; ++x) {
    uint8_t* out = cost + static_cast<size_t>(x) * dp;
    const int j0 = width - 1 - x + min_disp;  // rrev index of disparity index 0
    for (int i = 0; i < dp; i += n) {
      auto acc = hn::Zero(d8);
      for (int p = 0; p < nplanes; ++p) {
        const auto l = hn::Set(d8, left[p][x]);
        acc = hn::Add(acc, hn::PopulationCount(hn::Xor(l, hn::LoadU(d8, rrev[p] + j0 + i))));
      }
      hn::StoreU(acc, d8, out + i);
    }
    // Still-possible range: 0 <= x - min_disp - i <= width - 1.
    const int hi = std::min(d - 1, x - min_disp);
    const int lo = std::max(0, x - min_disp - (width - 1));
    if (hi < lo) {
      std::memset(out, invalid_cost, d);
      continue;
    }
    if (lo > 0) std::memset(out, invalid_cost, lo);
    if (hi < d - 1) std::memset(out + hi + 1, invalid_cost, d - 1 - hi);
  }
}

// Min of all u8 lanes (not on the scalar target): halve to 128 bits, pair bytes, then MinLane of u16.
template <class D, class V>
HWY_INLINE uint16_t MinLane8(D d, V v) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  const hn::Half<D> dh;
  const hn::Half<decltype(dh)> dq;
  const auto v256 = hn::Min(hn::LowerHalf(dh, v), hn::UpperHalf(dh, v));
  const auto v128 = hn::Min(hn::LowerHalf(dq, v256), hn::UpperHalf(dq, v256));
#elif HWY_TARGET == HWY_AVX2
  const hn::Half<D> dq;
  const auto v128 = hn::Min(hn::LowerHalf(dq, v), hn::UpperHalf(dq, v));
#else
  const D dq = d;
  const V v128 = v;
#endif
  (void)d;
  const hn::Repartition<uint16_t, decltype(dq)> dw;
  const auto w = hn::BitCast(dw, v128);
  const auto m = hn::Min(hn::And(w, hn::Set(dw, 0xFF)), hn::ShiftRight<8>(w));
  return hn::GetLane(hn::MinOfLanes(dw, m));
}

#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
// The u8 minima of up to four 64-lane vectors in one reduction tree: the vectors share the shuffles (each
// stage halves two vectors into one), about half the instructions of four separate reductions.
template <int NP, class V>
HWY_INLINE void MinLanes8Joint(const V* v, uint16_t* out) {
  static_assert(NP >= 1 && NP <= 4, "up to four vectors");
  const __m512i a = v[0].raw, b = v[NP > 1 ? 1 : 0].raw;
  const __m512i c = v[NP > 2 ? 2 : 0].raw, e = v[NP > 3 ? 3 : 0].raw;
  // 128-bit blocks: [a0..a3] x [b0..b3] -> [a0^a2, a1^a3, b0^b2, b1^b3] (^ = min), same for c, e.
  const __m512i ab = _mm512_min_epu8(_mm512_shuffle_i64x2(a, b, 0x44), _mm512_shuffle_i64x2(a, b, 0xEE));
  const __m512i ce = NP > 2 ? _mm512_min_epu8(_mm512_shuffle_i64x2(c, e, 0x44), _mm512_shuffle_i64x2(c, e, 0xEE)) : ab;
  // -> block k holds 16 partial minima of vector k.
  __m512i s = _mm512_min_epu8(_mm512_shuffle_i64x2(ab, ce, 0x88), _mm512_shuffle_i64x2(ab, ce, 0xDD));
  s = _mm512_min_epu8(s, _mm512_shuffle_epi32(s, _MM_PERM_BADC));  // 8 per block, in both qwords
  s = _mm512_min_epu8(s, _mm512_srli_epi64(s, 32));
  s = _mm512_min_epu8(s, _mm512_srli_epi64(s, 16));
  s = _mm512_min_epu8(s, _mm512_srli_epi64(s, 8));  // byte 0 of each qword: the minimum of its block
#if HWY_TARGET == HWY_AVX3_DL
  const __m512i gather = _mm512_set_epi32(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x30201000);
  const uint32_t r =
      static_cast<uint32_t>(_mm_cvtsi128_si32(_mm512_castsi512_si128(_mm512_permutexvar_epi8(gather, s))));
  for (int k = 0; k < NP; ++k) out[k] = static_cast<uint16_t>((r >> (8 * k)) & 0xFF);
#else
  const uint64_t r = static_cast<uint64_t>(_mm_cvtsi128_si64(_mm512_cvtepi64_epi8(s)));  // qword k -> byte k
  for (int k = 0; k < NP; ++k) out[k] = static_cast<uint16_t>((r >> (16 * k)) & 0xFF);
#endif
}
#endif

// Whether the horizontal path keeps its previous minimum as a broadcast vector: its dependency chain from one
// pixel to the next then runs in vector registers only (no trip through a scalar register and back).
template <typename T>
constexpr bool kVectorHMin =
    sizeof(T) == 1 && (HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL || HWY_TARGET == HWY_AVX2);

// The minimum of all u8 lanes, broadcast to every lane (kVectorHMin targets only).
template <class V>
HWY_INLINE V MinBroadcast8(V v) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  const __m256i v256 = _mm256_min_epu8(_mm512_castsi512_si256(v.raw), _mm512_extracti64x4_epi64(v.raw, 1));
  const __m128i v128 = _mm_min_epu8(_mm256_castsi256_si128(v256), _mm256_extracti128_si256(v256, 1));
  // u16 lanes: low byte min of the pair, high byte 0; then the u16 minimum lands in lane 0.
  const __m128i m = _mm_minpos_epu16(_mm_min_epu8(v128, _mm_srli_epi16(v128, 8)));
  return V{_mm512_broadcastb_epi8(m)};
#elif HWY_TARGET == HWY_AVX2
  const __m128i v128 = _mm_min_epu8(_mm256_castsi256_si128(v.raw), _mm256_extracti128_si256(v.raw, 1));
  const __m128i m = _mm_minpos_epu16(_mm_min_epu8(v128, _mm_srli_epi16(v128, 8)));
  return V{_mm256_broadcastb_epi8(m)};
#else
  return v;  // unused
#endif
}

// NP paths at one pixel, fused so the cost is loaded once and their sum stored once:
//   out_k = C + min(prev_k, prev_k(d +- 1) + P1, min_prev_k + P2_k) - min_prev_k,  out_min_k = min(out_k).
// A path that starts at this pixel passes an all-zero prev (and min 0), which gives out = C.
// Path 0 is the horizontal one: its prev/out are plain dp-lane buffers (no sentinels), neighbours by slides.
// T: the path-cost lane type, uint16_t or (narrow) uint8_t; both give the same values (no overflow is possible
// in 8 bits when C + P2 <= kMaxNarrow, and 255 acts as infinity); the sum is 16-bit either way.
template <typename T, int NP>
HWY_INLINE void FusedStep(const uint8_t* c, const T* const* prev, const uint16_t* prev_min, const uint16_t* p2,
                          T* const* out, uint16_t* out_min, uint16_t p1, const uint16_t* pad_mask, int d, int dp,
                          uint16_t* sum, hn::Vec<hn::ScalableTag<T>>* h_pminv) {
  const hn::ScalableTag<T> dt;
  using V = hn::Vec<decltype(dt)>;
  const int n = static_cast<int>(hn::Lanes(dt));
  const T inf = static_cast<T>(~T(0));
  const V vp1 = hn::Set(dt, static_cast<T>(p1));
  const V vinf = hn::Set(dt, inf);
  V vmin[NP], vcap[NP], vpmin[NP];
  for (int k = 0; k < NP; ++k) {
    vmin[k] = vinf;
    vcap[k] = hn::Set(dt, static_cast<T>(std::min<int>(inf, prev_min[k] + p2[k])));
    vpmin[k] = hn::Set(dt, static_cast<T>(prev_min[k]));
  }
  if constexpr (kVectorHMin<T>) {
    // prev_min[0] is not used: the vector holds it (0 at the first pixel, where p2[0] is 0 too).
    vpmin[0] = *h_pminv;
    vcap[0] = hn::SaturatedAdd(vpmin[0], hn::Set(dt, static_cast<T>(p2[0])));  // p2 < 255 when narrow
  }
  V h_lower = vinf, h_cur = hn::LoadU(dt, prev[0]);
  // Highway's Iota builds its vector through memory: make it once (only the padded last chunk needs it).
  const V iota = sizeof(T) == 1 && dp > d ? hn::Iota(dt, 0) : hn::Zero(dt);
  for (int i = 0; i < dp; i += n) {
    V cv;
    if constexpr (sizeof(T) == 1) {
      cv = hn::LoadU(dt, c + i);
    } else {
      const hn::Rebind<uint8_t, decltype(dt)> d8;
      cv = hn::PromoteTo(dt, hn::LoadU(d8, c + i));
    }
    const bool pad = i + n > d;
    V mask = hn::Zero(dt);
    if (pad) {
      if constexpr (sizeof(T) == 1) {
        mask = hn::IfThenElseZero(hn::Lt(iota, hn::Set(dt, static_cast<T>(std::max(0, d - i)))), vinf);
        mask = hn::Xor(mask, vinf);  // all bits set in the lanes at or past d
      } else {
        mask = hn::LoadU(dt, pad_mask + i);
      }
    }
    const V h_upper = i + n < dp ? hn::LoadU(dt, prev[0] + i + n) : vinf;
    V vals[NP];
    {
      V lm, lp;
      if constexpr (sizeof(T) == 1) {
        lm = SlideUp1(dt, h_lower, h_cur);
        lp = SlideDown1(dt, h_cur, h_upper);
      } else {
        lm = SlideUp1(dt, h_lower, h_cur);
        lp = SlideDown1(dt, h_cur, h_upper);
      }
      const V t = hn::Min(hn::Min(h_cur, hn::Min(hn::SaturatedAdd(lm, vp1), hn::SaturatedAdd(lp, vp1))), vcap[0]);
      vals[0] = hn::Add(hn::Sub(cv, vpmin[0]), t);  // (C - min) first: off the chain through t
    }
    h_lower = h_cur;
    h_cur = h_upper;
    for (int k = 1; k < NP; ++k) {
      const T* pr = prev[k] + i;
      const V l0 = hn::LoadU(dt, pr);
      const V lm = hn::SaturatedAdd(hn::LoadU(dt, pr - 1), vp1);
      const V lp = hn::SaturatedAdd(hn::LoadU(dt, pr + 1), vp1);
      const V t = hn::Min(hn::Min(l0, hn::Min(lm, lp)), vcap[k]);
      vals[k] = hn::Add(cv, hn::Sub(t, vpmin[k]));
    }
    for (int k = 0; k < NP; ++k) {
      if (pad) vals[k] = hn::Or(vals[k], mask);
      hn::StoreU(vals[k], dt, out[k] + i);
      vmin[k] = hn::Min(vmin[k], vals[k]);
    }
    if constexpr (sizeof(T) == 1) {
#if HWY_TARGET != HWY_SCALAR
      const hn::Half<decltype(dt)> dh;
      const hn::Repartition<uint16_t, decltype(dt)> d16;
      auto lo = hn::PromoteTo(d16, hn::LowerHalf(dh, vals[0]));
      auto hi = hn::PromoteTo(d16, hn::UpperHalf(dh, vals[0]));
      for (int k = 1; k < NP; ++k) {
        lo = hn::Add(lo, hn::PromoteTo(d16, hn::LowerHalf(dh, vals[k])));
        hi = hn::Add(hi, hn::PromoteTo(d16, hn::UpperHalf(dh, vals[k])));
      }
      hn::StoreU(lo, d16, sum + i);
      hn::StoreU(hi, d16, sum + i + n / 2);
#endif
    } else {
      V total = vals[0];
      for (int k = 1; k < NP; ++k) total = hn::Add(total, vals[k]);
      hn::StoreU(total, dt, sum + i);
    }
  }
  if constexpr (kVectorHMin<T>) {
    *h_pminv = MinBroadcast8(vmin[0]);
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
    if constexpr (NP > 1) MinLanes8Joint<NP - 1>(vmin + 1, out_min + 1);
#else
    for (int k = 1; k < NP; ++k) out_min[k] = MinLane8(dt, vmin[k]);
#endif
    return;
  }
  for (int k = 0; k < NP; ++k) {
    if constexpr (sizeof(T) == 1) {
#if HWY_TARGET != HWY_SCALAR
      out_min[k] = MinLane8(dt, vmin[k]);
#endif
    } else {
      out_min[k] = MinLane(dt, vmin[k]);
    }
  }
}

// One row of a pass: the horizontal path (left-to-right if kPathRight, else right-to-left) sweeps x in its
// direction; the paths from the previous row only read that row, so they go along in the same sweep.
// Step(s) handles the s-th pixel of the sweep.
template <typename T, int NP>
class RowSweep {
 public:
  // Everything Step reads is copied in here: the sweep object lives in registers and on the stack of
  // PassRowsN, so the kernel's vector stores (which may alias any memory) do not force reloads of it.
  RowSweep(const PassRowArgs& a, const int* row_paths)
      : w_(a.width),
        dp_(a.dp),
        d_(a.d),
        ascending_((a.paths & kPathRight) != 0),
        first_row_(a.first_row),
        p1_(a.p1),
        cost_(a.cost),
        sum_(a.sum),
        p2h_(a.p2_row[0]),
        pad_mask_(a.pad_mask),
        zeros_(static_cast<const T*>(a.zeros)) {
    hb_[0] = static_cast<T*>(a.h_buf);
    hb_[1] = static_cast<T*>(a.h_buf) + a.dp;
    const int offsets[3] = {0, -1, 1};
    for (int j = 0; j + 1 < NP; ++j) {
      const PathRowBuffers& b = a.rows[row_paths[j]];
      dx_[j] = offsets[row_paths[j]];
      p2_[j] = a.p2_row[1 + row_paths[j]];
      prev_l_[j] = static_cast<const T*>(b.prev_l) + kOff;
      prev_min_[j] = b.prev_min;
      cur_l_[j] = static_cast<T*>(b.cur_l) + kOff;
      cur_min_[j] = b.cur_min;
    }
  }

  // Interior: not the first row, and 0 < s < w - 1 (every path's previous pixel inside the image), so the
  // per-path checks drop out of the sweep's scalar work.
  template <bool kInterior = false>
  HWY_INLINE void Step(int s) {
    const int w = w_, dp = dp_;
    const size_t ls = static_cast<size_t>(dp) + kOff;
    const T* prev[NP] = {};
    uint16_t prev_min[NP] = {}, p2[NP] = {}, out_min[NP] = {};
    T* out[NP] = {};
    const int x = ascending_ ? s : w - 1 - s;
    const bool h_first = !kInterior && s == 0;
    prev[0] = h_first ? zeros_ : hb_[s & 1];
    prev_min[0] = h_first ? 0 : h_min_;
    p2[0] = h_first ? 0 : p2h_[x];
    out[0] = hb_[(s + 1) & 1];
    for (int j = 0; j + 1 < NP; ++j) {
      const int xp = x + dx_[j];
      const bool first = !kInterior && (first_row_ || xp < 0 || xp >= w);
      prev[j + 1] = first ? zeros_ : prev_l_[j] + static_cast<size_t>(xp) * ls;
      prev_min[j + 1] = first ? 0 : prev_min_[j][xp];
      p2[j + 1] = first ? 0 : p2_[j][x];
      out[j + 1] = cur_l_[j] + static_cast<size_t>(x) * ls;
    }
    FusedStep<T, NP>(cost_ + static_cast<size_t>(x) * dp, prev, prev_min, p2, out, out_min, p1_, pad_mask_, d_, dp,
                     sum_ + static_cast<size_t>(x) * dp, &h_minv_);
    h_min_ = out_min[0];
    for (int j = 0; j + 1 < NP; ++j) cur_min_[j][x] = out_min[j + 1];
  }

 private:
  static constexpr size_t kOff = kRowDataOffsetBytes / sizeof(T);  // data offset of a pixel in the row buffers

  int w_, dp_, d_;
  bool ascending_, first_row_;
  uint16_t p1_;
  const uint8_t* cost_;
  uint16_t* sum_;
  const uint16_t *p2h_, *pad_mask_;
  const T* zeros_;
  T* hb_[2];
  uint16_t h_min_ = 0;
  hn::Vec<hn::ScalableTag<T>> h_minv_ = hn::Zero(hn::ScalableTag<T>());  // kVectorHMin: h_min_ in every lane
  int dx_[NP > 1 ? NP - 1 : 1] = {};                                     // x offset of each row path's previous pixel
  const T* prev_l_[NP > 1 ? NP - 1 : 1] = {};
  const uint16_t* p2_[NP > 1 ? NP - 1 : 1] = {};  // P2 row of each row path
  const uint16_t* prev_min_[NP > 1 ? NP - 1 : 1] = {};
  T* cur_l_[NP > 1 ? NP - 1 : 1] = {};
  uint16_t* cur_min_[NP > 1 ? NP - 1 : 1] = {};
};

// One row, or two consecutive rows of the pass interleaved: the second runs two pixels behind the first, which
// is all it needs of it (x - 1, x, x + 1), so the two horizontal dependency chains overlap in the CPU.
template <typename T, int NP>
void PassRowsN(const PassRowArgs& a, const PassRowArgs* b, const int* row_paths) {
  const int w = a.width;
  RowSweep<T, NP> first(a, row_paths);
  if (!b) {
    if (a.first_row || w < 3) {
      for (int s = 0; s < w; ++s) first.Step(s);
    } else {
      first.Step(0);
      for (int s = 1; s + 1 < w; ++s) first.template Step<true>(s);
      first.Step(w - 1);
    }
    return;
  }
  RowSweep<T, NP> second(*b, row_paths);
  for (int s = 0; s < w + 2; ++s) {
    if (s < w) first.Step(s);
    if (s >= 2) second.Step(s - 2);
  }
}

template <typename T>
void PassRowsT(const PassRowArgs& a, const PassRowArgs* b) {
  int row_paths[3] = {0, 0, 0}, nrow = 0;
  if (a.paths & kPathVert) row_paths[nrow++] = 0;
  if (a.paths & kPathDiagA) row_paths[nrow++] = 1;
  if (a.paths & kPathDiagB) row_paths[nrow++] = 2;
  switch (nrow) {
    case 0: PassRowsN<T, 1>(a, b, row_paths); break;
    case 1: PassRowsN<T, 2>(a, b, row_paths); break;
    case 2: PassRowsN<T, 3>(a, b, row_paths); break;
    default: PassRowsN<T, 4>(a, b, row_paths); break;
  }
}

void PassRows(const PassRowArgs& a, const PassRowArgs* b) {
#if HWY_TARGET != HWY_SCALAR
  if (a.narrow) return PassRowsT<uint8_t>(a, b);
#endif
  PassRowsT<uint16_t>(a, b);
}

// How far ahead (pixels) WtaRow fetches the stored sums it reads (the sum volume is far larger than the
// caches, and the hardware prefetcher alone leaves the loads waiting; prefetching the pass kernels' stores
// measured slower).
constexpr int kPrefetchPixels = 12;

void WtaRow(const uint16_t* a, const uint16_t* b, int width, int min_disp, int d, int dp, uint16_t* tscratch,
            uint32_t* rscratch, WtaPixel* out, int16_t* right_best) {
  const hn::ScalableTag<uint16_t> d16;
  using V = hn::Vec<decltype(d16)>;
  const int n16 = static_cast<int>(hn::Lanes(d16));
  const V vinf = hn::Set(d16, kInf);
  // Highway's Iota goes through memory (a store-forwarding stall per call): build the index vector once.
  const V iota16 = hn::Iota(d16, 0);
  const RightWta right = StartRightWta(d16, tscratch + dp, rscratch, width, dp);
  for (int x = 0; x < width; ++x) {
    const PossibleRange range = PossibleAt(x, min_disp, d, width, dp);
    const size_t off = static_cast<size_t>(x) * dp;
    V vmin = vinf;
    V lower_c = vinf, lower_i = hn::Zero(d16);
    for (int i = 0; i < dp; i += n16) {
      V v = hn::LoadU(d16, a + off + i);
      if (b) {
        // b is the other pass's sums, stored long ago (far out of cache): fetch a few pixels ahead.
        if (x + kPrefetchPixels < width) hwy::Prefetch(b + off + kPrefetchPixels * static_cast<size_t>(dp) + i);
        v = hn::Add(v, hn::LoadU(d16, b + off + i));
      }
      v = MaskImpossible(d16, v, i, range, iota16);
      hn::StoreU(v, d16, tscratch + i);
      vmin = hn::Min(vmin, v);
      RightWtaChunk(d16, right, x, i, v, iota16, lower_c, lower_i);
    }
    RightWtaRetire(d16, right, x, lower_c, lower_i);
    LeftWinner(d16, tscratch, vmin, range, d, dp, iota16, out + x);
  }
  FinishRightWta(right, min_disp, right_best);
}

void BlockRow(const BlockRowArgs& args);  // block_kernels.cpp (the same targets)

const Kernels* GetTargetKernels() {
  static const Kernels k = {hwy::TargetName(HWY_TARGET),
                            static_cast<int>(hn::Lanes(hn::ScalableTag<uint8_t>())),
                            HWY_TARGET != HWY_SCALAR,
                            &CensusRow,
                            &CensusRow8,
                            &CostRow,
                            &PassRows,
                            &WtaRow,
                            &BlockRow};
  return &k;
}

}  // namespace HWY_NAMESPACE
}  // namespace stereorig::sgm
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <cctype>

#include "stereorig/core/error.h"

namespace stereorig::sgm {
HWY_EXPORT(GetTargetKernels);

namespace {

struct Entry {
  std::string name;
  const Kernels* kernels;
};

std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// Index of a target in Highway's dispatch table (see HWY_EXPORT): the emulated one is the last entry.
size_t TableIndex(int64_t target) {
  if (target == HWY_EMU128 || target == HWY_SCALAR) return HWY_MAX_DYNAMIC_TARGETS + 1;
  return static_cast<size_t>(
      hwy::Num0BitsBelowLS1Bit_Nonzero64(static_cast<uint64_t>(HWY_CHOSEN_TARGET_SHIFT(target))));
}

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e;
    bool portable = false;
    for (int64_t t : hwy::SupportedAndGeneratedTargets()) {
      const Kernels* k = HWY_DISPATCH_TABLE(GetTargetKernels)[TableIndex(t)]();
      e.push_back({Lower(k->name), k});
      portable = portable || t == HWY_EMU128 || t == HWY_SCALAR;
    }
    if (!portable) {
      const Kernels* k = HWY_DISPATCH_TABLE(GetTargetKernels)[HWY_MAX_DYNAMIC_TARGETS + 1]();
      e.push_back({Lower(k->name), k});
    }
    return e;
  }();
  return entries;
}

}  // namespace

const Kernels& GetKernels(const std::string& name) {
  const auto& entries = Entries();
  if (name == "auto") return *entries.front().kernels;
  for (const Entry& e : entries)
    if (e.name == Lower(name)) return *e.kernels;
  std::string list;
  for (const Entry& e : entries) list += (list.empty() ? "" : ", ") + e.name;
  throw InvalidArgument("simd: expected 'auto' or one of " + list + ", got '" + name + "'");
}

std::vector<std::string> AvailableTargets() {
  std::vector<std::string> names;
  for (const Entry& e : Entries()) names.push_back(e.name);
  return names;
}

}  // namespace stereorig::sgm
#endif  // HWY_ONCE
