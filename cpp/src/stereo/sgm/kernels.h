#pragma once
// The hot loops of the stereo matchers, one table of function pointers per SIMD target (Google Highway
// compiles kernels.cpp once per target; the portable one is "emu128"). Every kernel is integer-only, so all
// targets give bit-identical results. No OpenCV in here.
#include <cstdint>
#include <string>
#include <vector>

namespace stereorig::sgm {

constexpr uint16_t kInf = 0xFFFF;  // "no value" of path costs and total costs
constexpr int kMaxNarrow = 254;    // 8-bit path costs stay below their infinity (255) when C + P2 <= this

// Path kinds a pass row can run (bit flags). "prev row" is the row processed just before in the pass:
// y - 1 in a top-down pass, y + 1 in a bottom-up one, so the same kernel serves both.
enum PathFlags : int {
  kPathRight = 1,  // from x - 1, same row
  kPathLeft = 2,   // from x + 1, same row
  kPathVert = 4,   // from x, prev row
  kPathDiagA = 8,  // from x - 1, prev row
  kPathDiagB = 16  // from x + 1, prev row
};

// Row buffers of one path that needs the previous row (vertical, diagonals). Pixel x's costs live at
// l + x * (dp + o) + o, o = kRowDataOffsetBytes / sizeof(element) (elements of the path-cost type: uint16_t,
// or uint8_t when `narrow`), with "infinite" sentinels (all bits set) just before and after, set once by the
// caller: with l 64-byte aligned, every pixel's costs start on a cache line (no split stores).
constexpr int kRowDataOffsetBytes = 64;
struct PathRowBuffers {
  void* prev_l;
  uint16_t* prev_min;
  void* cur_l;
  uint16_t* cur_min;
};

struct PassRowArgs {
  const uint8_t* cost;       // width * dp matching costs of the row
  int width, dp, d;          // image width, padded and real disparity counts
  const uint16_t* pad_mask;  // dp entries: 0 for d < this->d, kInf for padding lanes
  uint16_t p1;
  // P2 of the step into pixel x of this row along each path, p2_row[k][x]: k = 0 the horizontal path (from
  // its previous pixel; not read at the first one), 1..3 the vertical and diagonal A / B paths (from the
  // previous row; not read when first_row or when that pixel is outside the image). Precomputed per image.
  const uint16_t* p2_row[4];
  bool first_row;
  int paths;               // PathFlags: exactly one of kPathRight / kPathLeft, any of the others
  PathRowBuffers rows[3];  // vertical, diag A, diag B
  bool narrow;             // 8-bit path costs (allowed when max cost + P2 <= kMaxNarrow; exact, twice the lanes)
  void* h_buf;             // 2 * dp path-cost elements for the horizontal path (64-byte aligned)
  const void* zeros;       // dp + 2 zero elements, from index -1: the "previous pixel" of a path that starts
  uint16_t* sum;           // width * dp output: sum of this pass's path costs
};

// Result of the winner-take-all of one pixel (disparity index = d - min_disparity).
struct WtaPixel {
  int16_t best;     // -1: no valid disparity
  uint16_t cost;    // cost at best
  uint16_t second;  // lowest cost with |d - best| > 1 (kInf if none)
  uint16_t before;  // cost at best - 1 (kInf if none)
  uint16_t after;   // cost at best + 1 (kInf if none)
};

// One row of the block matcher (sum of absolute differences over a (2 radius + 1)^2 window). The column sums
// colsum[u * dp + i] (padded column u in [0, width + 2 radius), disparity index i in [0, dp)) gain |L - R| of the
// row entering the window and lose that of the row leaving it (sub_left null: none leaves); then, with out set,
// the window sums cost(x) = colsum(x) + ... + colsum(x + 2 radius) go straight into the winner-take-all of
// wta_row (same outputs as wta_row on those costs). Right rows are reversed: R of padded column u - min_disp - i
// is right[width + 2 radius - 1 + min_disp - u + i], which must be readable for every u and i < dp; entries
// outside the padded row only reach disparities that are impossible at every pixel, which the winner-take-all
// masks. Lane arithmetic is 16-bit: (2 radius + 1)^2 * 255 must stay below kInf.
struct BlockRowArgs {
  const uint8_t* add_left;   // padded left row entering the window
  const uint8_t* add_right;  // its right row, reversed (see above)
  const uint8_t* sub_left;   // the rows leaving it, or null
  const uint8_t* sub_right;
  uint16_t* colsum;  // (width + 2 radius) * dp
  int width, radius, min_disp, d, dp;
  uint16_t* acc;        // dp entries
  uint16_t* tscratch;   // 3 * dp entries (64-byte aligned), as wta_row
  uint32_t* rscratch;   // width + dp entries
  WtaPixel* out;        // width winners, or null: update the column sums only
  int16_t* right_best;  // width right winners (with out)
};

struct Kernels {
  const char* name;
  int lanes8;       // dp must be a multiple of this
  bool has_narrow;  // pass_row supports narrow (8-bit) path costs (not on the 1-lane scalar target)
  // Census planes of one row: rows[0..h) point at the window's padded grey rows (pixel x at rows[i][x],
  // x in [-rx, width + rx + 64)), bit k of the descriptor compares window pixel k with the centre.
  // Writes planes[p][x] for p < ceil((w*h - 1) / 8), x in [0, round_up(width, 64)).
  void (*census_row)(const uint16_t* const* rows, int width, int win_w, int win_h, uint8_t* const* planes);
  // census_row on 8-bit rows (the same descriptors when every grey value fits in 8 bits).
  void (*census_row8)(const uint8_t* const* rows, int width, int win_w, int win_h, uint8_t* const* planes);
  // Hamming costs of one row: left planes at x, right planes reversed (rrev[p][j] = right[p][width-1-j]
  // for j in [min_j, max_j), padded outside the image). cost[x * dp + d] for d < dp; d outside the
  // still-possible range gets invalid_cost.
  void (*cost_row)(const uint8_t* const* left, const uint8_t* const* rrev, int nplanes, int width, int min_disp, int d,
                   int dp, uint8_t invalid_cost, uint8_t* cost);
  // One row of a pass, or (second != null) two consecutive rows interleaved; second's previous-row buffers are
  // first's current ones, and its current ones first's previous ones (free once first has moved 2 px on).
  void (*pass_rows)(const PassRowArgs& first, const PassRowArgs* second);
  // Winner-take-all of one row of totals a + b (b may be null; kInf outside the still-possible range), and the
  // best disparity index of every right pixel (-1 if none; smallest index on ties).
  // tscratch: 3 * dp entries (64-byte aligned); rscratch: width + dp entries.
  void (*wta_row)(const uint16_t* a, const uint16_t* b, int width, int min_disp, int d, int dp, uint16_t* tscratch,
                  uint32_t* rscratch, WtaPixel* out, int16_t* right_best);
  void (*block_row)(const BlockRowArgs& args);
};

// The kernels of a target: "auto" (the best this CPU runs) or a name of AvailableTargets().
const Kernels& GetKernels(const std::string& name);
// Names of the targets this CPU runs, best first; the portable one ("scalar" or "emu128") last.
std::vector<std::string> AvailableTargets();

}  // namespace stereorig::sgm
