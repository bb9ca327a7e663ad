// The block matcher's row kernel, compiled once per Highway target like sgm/kernels.cpp (the same target
// list: its table points here). One sweep over the padded columns does everything a row needs: the column
// sums gain the entering row's |L - R| and lose the leaving row's, the window sum of each pixel follows from
// a running sum, and the pixel's costs go straight into the winner-take-all while they are in L1. Nothing
// the size of a cost row is written or read again.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "stereo/block_kernels.cpp"
// Must match sgm/kernels.cpp: its kernel table takes BlockRow from every target compiled here.
#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#ifndef HWY_WANT_AVX3_DL
#define HWY_WANT_AVX3_DL
#endif
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "stereo/sgm/kernels.h"
#include "stereo/sgm/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace stereorig::sgm {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// |a - b| of 8-bit values held in 16-bit lanes (the difference fits a signed 16-bit lane).
template <class D, class V>
HWY_INLINE V AbsDiff16(D d16, V a, V b) {
  const hn::RebindToSigned<D> di16;
  return hn::BitCast(d16, hn::Abs(hn::BitCast(di16, hn::Sub(a, b))));
}

// One padded column of a row update: its left pixels (entering and leaving row), their right rows at
// disparity index 0, and its sums. Read out of BlockRowArgs into locals: Highway's stores may alias anything,
// so the compiler would otherwise reload the fields after every store.
struct Column {
  uint8_t add_l, sub_l;
  const uint8_t *add_r, *sub_r;
  uint16_t* cs;
};

// Chunk i of a column's sums: plus the entering row's |L - R| and, with kSub, minus the leaving row's; stored
// back and returned. add_l / sub_l: the column's left pixels, broadcast.
template <bool kSub, class D, class V>
HWY_INLINE V UpdateChunk(D d16, const Column& k, V add_l, V sub_l, int i) {
  const hn::Rebind<uint8_t, D> d8;
  V c = hn::Add(hn::LoadU(d16, k.cs + i), AbsDiff16(d16, add_l, hn::PromoteTo(d16, hn::LoadU(d8, k.add_r + i))));
  if (kSub) c = hn::Sub(c, AbsDiff16(d16, sub_l, hn::PromoteTo(d16, hn::LoadU(d8, k.sub_r + i))));
  hn::StoreU(c, d16, k.cs + i);
  return c;
}

template <bool kSub, bool kWta>
void BlockRowT(const BlockRowArgs& a) {
  const hn::ScalableTag<uint16_t> d16;
  using V = hn::Vec<decltype(d16)>;
  const int n16 = static_cast<int>(hn::Lanes(d16));
  const int width = a.width, dp = a.dp, d = a.d, min_disp = a.min_disp, r2 = 2 * a.radius, pw = width + r2;
  const uint8_t *add_left = a.add_left, *add_right = a.add_right, *sub_left = a.sub_left, *sub_right = a.sub_right;
  uint16_t* const colsum = a.colsum;
  // Reversed right rows: R(u - min_disp - i) = right[base - u + i].
  const ptrdiff_t base = static_cast<ptrdiff_t>(pw) - 1 + min_disp;
  auto column = [=](int u) {
    return Column{add_left[u], kSub ? sub_left[u] : uint8_t{0}, add_right + (base - u),
                  kSub ? sub_right + (base - u) : nullptr, colsum + static_cast<size_t>(u) * dp};
  };
  if (!kWta) {
    for (int u = 0; u < pw; ++u) {
      const Column k = column(u);
      const V add_l = hn::Set(d16, k.add_l), sub_l = hn::Set(d16, k.sub_l);
      for (int i = 0; i < dp; i += n16) (void)UpdateChunk<kSub>(d16, k, add_l, sub_l, i);
    }
    return;
  }
  // The running sum acc = colsum(x) + ... + colsum(x + 2r - 1), started over the first 2r columns.
  uint16_t* const acc = a.acc;
  for (int i = 0; i < dp; i += n16) hn::StoreU(hn::Zero(d16), d16, acc + i);
  for (int u = 0; u < r2; ++u) {
    const Column k = column(u);
    const V add_l = hn::Set(d16, k.add_l), sub_l = hn::Set(d16, k.sub_l);
    for (int i = 0; i < dp; i += n16) {
      const V c = UpdateChunk<kSub>(d16, k, add_l, sub_l, i);
      hn::StoreU(hn::Add(hn::LoadU(d16, acc + i), c), d16, acc + i);
    }
  }
  const V vinf = hn::Set(d16, kInf);
  const V iota16 = hn::Iota(d16, 0);  // built once: Iota goes through memory
  uint16_t* const t = a.tscratch;
  WtaPixel* const out = a.out;
  const RightWta right = StartRightWta(d16, a.tscratch + dp, a.rscratch, width, dp);
  for (int x = 0; x < width; ++x) {
    const Column k = column(x + r2);
    const V add_l = hn::Set(d16, k.add_l), sub_l = hn::Set(d16, k.sub_l);
    const PossibleRange range = PossibleAt(x, min_disp, d, width, dp);
    const uint16_t* leaving = colsum + static_cast<size_t>(x) * dp;  // updated 2r columns ago
    V vmin = vinf;
    V lower_c = vinf, lower_i = hn::Zero(d16);
    for (int i = 0; i < dp; i += n16) {
      const V v = hn::Add(hn::LoadU(d16, acc + i), UpdateChunk<kSub>(d16, k, add_l, sub_l, i));
      hn::StoreU(hn::Sub(v, hn::LoadU(d16, leaving + i)), d16, acc + i);
      const V c = MaskImpossible(d16, v, i, range, iota16);
      hn::StoreU(c, d16, t + i);
      vmin = hn::Min(vmin, c);
      RightWtaChunk(d16, right, x, i, c, iota16, lower_c, lower_i);
    }
    RightWtaRetire(d16, right, x, lower_c, lower_i);
    LeftWinner(d16, t, vmin, range, d, dp, iota16, out + x);
  }
  FinishRightWta(right, min_disp, a.right_best);
}

void BlockRow(const BlockRowArgs& a) {
  if (!a.out) return a.sub_left ? BlockRowT<true, false>(a) : BlockRowT<false, false>(a);
  return a.sub_left ? BlockRowT<true, true>(a) : BlockRowT<false, true>(a);
}

}  // namespace HWY_NAMESPACE
}  // namespace stereorig::sgm
HWY_AFTER_NAMESPACE();
