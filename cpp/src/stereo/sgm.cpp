// Semi-global matching: census cost, path aggregation in two passes (top-down and bottom-up) over strips of
// rows, winner-take-all and the shared post-processing.
#include "stereorig/stereo/sgm.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <vector>

#include "stereo/match_common.h"
#include "stereo/sgm/kernels.h"
#include "stereo/sgm/strips.h"
#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"

namespace stereorig {

using stereo_detail::RoundUp;

namespace {

template <typename T>
using Buffer = std::vector<T>;

// Uninitialised storage that only grows: no page faults or clearing of large buffers on every frame.
// 64-byte aligned, so rows whose size is a multiple of 64 bytes start on cache lines.
template <typename T>
class RawBuffer {
 public:
  T* Get(size_t n) {
    if (n > size_) {
      data_.reset(new T[n + 64 / sizeof(T)]);
      size_ = n;
    }
    return stereo_detail::Align64(data_.get());
  }

 private:
  std::unique_ptr<T[]> data_;
  size_t size_ = 0;
};

void CheckSgmOptions(const StereoSGMOptions& o) {
  stereo_detail::CheckMatchOptions(o);
  Require(o.paths == 4 || o.paths == 5 || o.paths == 8, "paths", "expected 4, 5 or 8, got " + std::to_string(o.paths));
  Require(o.census_width >= 1 && o.census_width % 2 == 1 && o.census_height >= 1 && o.census_height % 2 == 1 &&
              o.census_width * o.census_height >= 2 && o.census_width * o.census_height <= 65,
          "census",
          "expected odd width and height with 2 <= width * height <= 65 (e.g. 9x7, 5x5), got " +
              std::to_string(o.census_width) + "x" + std::to_string(o.census_height));
  Require(o.intensity_weight >= 0 && o.intensity_weight <= 64, "intensity_weight",
          "expected 0..64, got " + std::to_string(o.intensity_weight));
  Require(o.intensity_truncation >= 0 && o.intensity_truncation <= 255, "intensity_truncation",
          "expected 0..255, got " + std::to_string(o.intensity_truncation));
  const int cmax = o.census_width * o.census_height - 1 + (o.intensity_truncation * o.intensity_weight) / 16;
  Require(cmax <= 255, "intensity_weight",
          "census bits + intensity_truncation * intensity_weight / 16 must be <= 255, got " + std::to_string(cmax));
  Require(o.p1 >= 0 && o.p1 <= 2000, "p1", "expected 0..2000, got " + std::to_string(o.p1));
  Require(o.p2 >= o.p1 && o.p2 <= 8000 - cmax, "p2",
          "expected p1 <= p2 <= " + std::to_string(8000 - cmax) + ", got " + std::to_string(o.p2));
  Require(o.strip_rows >= 0, "strip_rows", "expected >= 0 (0 = automatic), got " + std::to_string(o.strip_rows));
  Require(o.p2_gradient >= 0 && o.p2_gradient <= 255, "p2_gradient",
          "expected 0..255 (0 = constant P2), got " + std::to_string(o.p2_gradient));
}

// Everything a pass needs, shared read-only by both passes of a strip.
struct Context {
  const sgm::Kernels* k;
  const StereoSGMOptions* o;
  int width, height, d, dp, nplanes, plane_stride;
  uint8_t invalid_cost;
  const uint8_t* planes_left;  // nplanes planes of height x plane_stride
  // Right planes reversed (index j = width - 1 - x), zero-padded to j in [rev_jmin, rev_jmin + rev_span):
  // row-major, the nplanes planes of a row next to each other (height x nplanes x rev_span).
  const uint8_t* planes_right_rev;
  int rev_jmin, rev_span;
  cv::Mat grey8_left, grey8_right;
  Buffer<uint16_t> pad_mask, p2_lut;
  // P2 of every step between neighbouring pixels of the left image (kernels.h, p2_row), kP2Tables tables of
  // height + 1 rows x (width + 2) entries, x from -1: horizontal (from x - 1), vertical (from y - 1), diagonal
  // from (x - 1, y - 1) and from (x + 1, y - 1). Both passes read them: computed once, off the sweeps.
  uint16_t* p2_tables = nullptr;
  uint16_t* P2Row(int table, int y) const {
    return p2_tables + (static_cast<size_t>(table) * (height + 1) + y) * (width + 2) + 1;
  }

  const uint8_t* Plane(const uint8_t* b, int p, int y) const {
    return b + (static_cast<size_t>(p) * height + y) * plane_stride;
  }
  // Pointer to j = 0 of right plane p in row y, reversed.
  const uint8_t* RevPlane(int p, int y) const {
    return planes_right_rev + (static_cast<size_t>(y) * nplanes + p) * rev_span - rev_jmin;
  }
};

void IntensityMix(const Context& c, int y, uint8_t* cost) {
  const int w = c.o->intensity_weight, t = c.o->intensity_truncation;
  if (w == 0) return;
  const uint8_t* gl = c.grey8_left.ptr<uint8_t>(y);
  const uint8_t* gr = c.grey8_right.ptr<uint8_t>(y);
  for (int x = 0; x < c.width; ++x) {
    uint8_t* row = cost + static_cast<size_t>(x) * c.dp;
    const int hi = std::min(c.d - 1, x - c.o->min_disparity);
    const int lo = std::max(0, x - c.o->min_disparity - (c.width - 1));
    for (int i = lo; i <= hi; ++i) {
      const int xr = x - c.o->min_disparity - i;
      row[i] = static_cast<uint8_t>(row[i] + (std::min(std::abs(gl[x] - gr[xr]), t) * w) / 16);
    }
  }
}

// One aggregation pass (top-down or bottom-up) that can be run in pieces: its path buffers persist between
// calls to Rows. Each row's sum either goes into the shared volume (the half of the strip this pass reaches
// first) or is added to the other pass's stored sum for that row and decided on the spot (winner-take-all and
// post-processing): every volume row is written once and read once, and the volume holds one strip only.
class Pass {
 public:
  Pass(const Context& c, int first, int step, int paths)
      : c_(c), y_(first), first_(first), step_(step), step_horizontal_right_((paths & sgm::kPathRight) != 0) {
    const int w = c.width, dp = c.dp;
    // Row buffers of the vertical and diagonal paths (see PassRowBuffers), in uint16_t units: room for 16-bit
    // costs and, when narrow, the same bytes hold 8-bit ones.
    ls_ = static_cast<size_t>(std::max(dp, 0)) + sgm::kRowDataOffsetBytes / sizeof(uint16_t);
    rrev_ptr_.resize(c.nplanes);
    left_ptr_.resize(c.nplanes);
    cost_[0].resize(static_cast<size_t>(w) * dp + 128);
    sum_[0].resize(static_cast<size_t>(w) * dp + 64);
    h_buf_[0].assign(2 * ls_ + 32, sgm::kInf);
    rows_.assign(6 * static_cast<size_t>(w) * ls_ + 32, sgm::kInf);
    mins_.assign(6 * static_cast<size_t>(w), 0);
    zeros_.assign(static_cast<size_t>(std::max(dp, 0)) + 2, 0);
    tscratch_.resize(3 * static_cast<size_t>(dp) + 32);
    rscratch_.resize(static_cast<size_t>(w) + dp);
    wta_.resize(w);
    right_best_.resize(w);
    a_.width = w;
    a_.dp = dp;
    a_.d = c.d;
    a_.pad_mask = c.pad_mask.data();
    a_.p1 = static_cast<uint16_t>(c.o->p1);
    a_.paths = paths;
    // 8-bit path costs when they cannot reach 255 (exact: the same values as 16-bit, twice the lanes).
    a_.narrow = c.k->has_narrow && c.invalid_cost + c.o->p2 <= sgm::kMaxNarrow;
    a_.zeros = a_.narrow ? static_cast<const void*>(reinterpret_cast<const uint8_t*>(zeros_.data()) + 1)
                         : static_cast<const void*>(zeros_.data() + 1);
    for (int r = 0; r < 3; ++r) {
      uint16_t* rows = stereo_detail::Align64(rows_.data());
      a_.rows[r].prev_l = rows + (2 * r) * w * ls_;
      a_.rows[r].cur_l = rows + (2 * r + 1) * w * ls_;
      a_.rows[r].prev_min = mins_.data() + (2 * r) * w;
      a_.rows[r].cur_min = mins_.data() + (2 * r + 1) * w;
    }
  }

  // Runs `count` rows. Rows inside [store_lo, store_hi) store their sums at volume row (y - volume_y0);
  // rows inside [decide_lo, decide_hi) are decided with the stored sums of the other pass; others warm up.
  // Matching costs: rows inside [store_lo, store_hi) are computed straight into the cost volume (row
  // y - volume_y0), where the other pass reads them when it decides those rows; rows being decided read them
  // from there; warm-up rows compute their own.
  void Rows(int count, int store_lo, int store_hi, int decide_lo, int decide_hi, uint16_t* volume, int volume_y0,
            uint8_t* cost_volume, cv::Mat* disparity, cv::Mat* confidence) {
    const int w = c_.width, dp = c_.dp;
    // One row at a time: the kernel can interleave two rows (two horizontal chains), but with the sweep state
    // held in registers that measured ~6% slower than single rows (register spills).
    for (int done = 0; done < count; ++done, y_ += step_) {
      const int y = y_;
      const bool stored = y >= store_lo && y < store_hi, deciding = y >= decide_lo && y < decide_hi;
      uint8_t* cost_row = stored || deciding ? cost_volume + static_cast<ptrdiff_t>(y - volume_y0) * w * dp : Cost(0);
      if (!deciding) Costs(y, cost_row);
      sgm::PassRowArgs r = a_;
      r.cost = cost_row;
      r.first_row = y == first_;
      r.p2_row[0] = c_.P2Row(0, y) + (step_horizontal_right_ ? 0 : 1);
      if (step_ > 0) {
        r.p2_row[1] = c_.P2Row(1, y);
        r.p2_row[2] = c_.P2Row(2, y);
        r.p2_row[3] = c_.P2Row(3, y);
      } else {  // steps from row y + 1: the reverse of the steps into it
        r.p2_row[1] = c_.P2Row(1, y + 1);
        r.p2_row[2] = c_.P2Row(3, y + 1) - 1;
        r.p2_row[3] = c_.P2Row(2, y + 1) + 1;
      }
      r.h_buf = stereo_detail::Align64(h_buf_[0].data());
      uint16_t* row_out = volume + static_cast<ptrdiff_t>(y - volume_y0) * w * dp;
      r.sum = y >= store_lo && y < store_hi ? row_out : Sum(0);
      c_.k->pass_rows(r, nullptr);
      for (auto& b : a_.rows) {
        std::swap(b.prev_l, b.cur_l);
        std::swap(b.prev_min, b.cur_min);
      }
      if (y < decide_lo || y >= decide_hi) continue;
      c_.k->wta_row(Sum(0), row_out, w, c_.o->min_disparity, c_.d, dp, stereo_detail::Align64(tscratch_.data()),
                    rscratch_.data(), wta_.data(), right_best_.data());
      stereo_detail::FinalizeRow(wta_.data(), right_best_.data(), w, y, c_.grey8_left, c_.grey8_right, *c_.o,
                                 disparity->ptr<float>(y), confidence->empty() ? nullptr : confidence->ptr<float>(y));
    }
  }

 private:
  uint8_t* Cost(int k) { return stereo_detail::Align64(cost_[k].data()); }  // row buffers, 64-byte aligned
  uint16_t* Sum(int k) { return stereo_detail::Align64(sum_[k].data()); }

  // Matching costs of row y (census Hamming distances, plus the optional intensity term).
  void Costs(int y, uint8_t* cost) {
    const int w = c_.width;
    // A private copy of the row's reversed right planes: the cost kernel reads each byte 64 times.
    const size_t span = static_cast<size_t>(c_.rev_span);
    rrev_.resize(c_.nplanes * span);
    std::memcpy(rrev_.data(), c_.RevPlane(0, y) + c_.rev_jmin, c_.nplanes * span);
    for (int p = 0; p < c_.nplanes; ++p) {
      rrev_ptr_[p] = rrev_.data() + p * span - c_.rev_jmin;
      left_ptr_[p] = c_.Plane(c_.planes_left, p, y);
    }
    c_.k->cost_row(left_ptr_.data(), rrev_ptr_.data(), c_.nplanes, w, c_.o->min_disparity, c_.d, c_.dp, c_.invalid_cost,
                   cost);
    IntensityMix(c_, y, cost);
  }

  const Context& c_;
  int y_, first_, step_;
  bool step_horizontal_right_;
  size_t ls_;
  Buffer<uint8_t> rrev_, cost_[1];
  std::vector<const uint8_t*> rrev_ptr_, left_ptr_;
  Buffer<uint16_t> sum_[1], h_buf_[1], rows_, mins_, zeros_, tscratch_;
  Buffer<uint32_t> rscratch_;
  Buffer<sgm::WtaPixel> wta_;
  Buffer<int16_t> right_best_;
  sgm::PassRowArgs a_{};
};

}  // namespace

struct StereoSGM::Workspace {
  std::mutex mutex;
  RawBuffer<uint8_t> planes_left, planes_right;
  RawBuffer<uint16_t> volume;  // one strip of summed path costs: upper half from pass A, lower half from B
  RawBuffer<uint8_t> costs;    // the matching costs of the strip's rows, computed once, read by both passes
  RawBuffer<uint16_t> p2;      // Context::p2_tables
};

StereoSGM::StereoSGM(const StereoSGMOptions& options) : options_(options), workspace_(std::make_shared<Workspace>()) {
  CheckSgmOptions(options_);
}

cv::Mat StereoSGM::Compute(const cv::Mat& left, const cv::Mat& right) const {
  return Compute(left, right, 0).disparity;
}

StereoResult StereoSGM::Compute(const cv::Mat& left, const cv::Mat& right, int outputs) const {
  const StereoSGMOptions& o = options_;
  stereo_detail::CheckPair(left, right, o);
  Require(o.census_width <= left.cols && o.census_height <= left.rows, "census",
          "window " + std::to_string(o.census_width) + "x" + std::to_string(o.census_height) +
              " is larger than the image (" + std::to_string(left.cols) + "x" + std::to_string(left.rows) + ")");
  const int threads = ThreadCount(o.num_threads);
  Context c;
  c.k = &sgm::GetKernels(o.simd);
  c.o = &o;
  c.width = left.cols;
  c.height = left.rows;
  c.d = o.num_disparities;
  c.dp = RoundUp(c.d, c.k->lanes8);
  const int nbits = o.census_width * o.census_height - 1;
  c.nplanes = (nbits + 7) / 8;
  c.invalid_cost = static_cast<uint8_t>(nbits + (o.intensity_truncation * o.intensity_weight) / 16);
  c.plane_stride = RoundUp(c.width, 64) + 64;

  cv::Mat g16l, g16r;  // 16-bit inputs only
  stereo_detail::GreyImages(left, right, &c.grey8_left, &c.grey8_right, &g16l, &g16r);
  c.pad_mask.assign(c.dp, 0);
  for (int i = c.d; i < c.dp; ++i) c.pad_mask[i] = sgm::kInf;
  c.p2_lut.resize(256);
  for (int g = 0; g < 256; ++g)
    c.p2_lut[g] =
        static_cast<uint16_t>(o.p2_gradient > 0 ? std::max(o.p1, o.p2 * o.p2_gradient / (o.p2_gradient + g)) : o.p2);

  // The workspace of this matcher, or a private one while another thread uses it.
  std::unique_lock<std::mutex> lock(workspace_->mutex, std::try_to_lock);
  std::unique_ptr<Workspace> own;
  Workspace& ws = lock.owns_lock() ? *workspace_ : *(own = std::make_unique<Workspace>());

  // Census planes of both images (rows in parallel), from grey copies padded by replication. The cost kernel
  // reads the right planes backwards: they are stored reversed, once, with zero padding either side.
  const size_t plane_bytes = static_cast<size_t>(c.nplanes) * c.height * c.plane_stride;
  c.rev_jmin = std::min(0, o.min_disparity);
  c.rev_span = std::max(c.width, c.width + o.min_disparity + c.dp) + 64 - c.rev_jmin;
  uint8_t* planes_l = ws.planes_left.Get(plane_bytes);
  uint8_t* planes_r = ws.planes_right.Get(static_cast<size_t>(c.nplanes) * c.height * c.rev_span);
  c.p2_tables = ws.p2.Get(4 * static_cast<size_t>(c.height + 1) * (c.width + 2));
  {
    const int rx = o.census_width / 2, ry = o.census_height / 2;
    cv::Mat pl, pr;
    // 8-bit inputs have 8-bit grey values (grey8 == grey16): the census runs on bytes, twice the lanes.
    const bool bytes = left.depth() == CV_8U;
    cv::copyMakeBorder(bytes ? c.grey8_left : g16l, pl, ry, ry, rx, rx + 64, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(bytes ? c.grey8_right : g16r, pr, ry, ry, rx, rx + 64, cv::BORDER_REPLICATE);
    ParallelFor(c.height, threads, [&](int y) {
      std::vector<uint8_t> right_row;  // the right planes of row y before reversal
      for (int side = 0; side < 2; ++side) {
        const cv::Mat& padded = side ? pr : pl;
        std::vector<const uint16_t*> rows(o.census_height);
        std::vector<const uint8_t*> rows8(o.census_height);
        for (int i = 0; i < o.census_height; ++i) {
          if (bytes) {
            rows8[i] = padded.ptr<uint8_t>(y + i) + rx;
          } else {
            rows[i] = padded.ptr<uint16_t>(y + i) + rx;
          }
        }
        std::vector<uint8_t*> out(c.nplanes);
        if (side == 0) {
          for (int p = 0; p < c.nplanes; ++p)
            out[p] = planes_l + (static_cast<size_t>(p) * c.height + y) * c.plane_stride;
        } else {
          right_row.resize(static_cast<size_t>(c.nplanes) * c.plane_stride);
          for (int p = 0; p < c.nplanes; ++p) out[p] = right_row.data() + static_cast<size_t>(p) * c.plane_stride;
        }
        if (bytes) {
          c.k->census_row8(rows8.data(), c.width, o.census_width, o.census_height, out.data());
        } else {
          c.k->census_row(rows.data(), c.width, o.census_width, o.census_height, out.data());
        }
      }
      {
        // P2 tables, row y (and the unused row `height` once).
        const uint8_t* g = c.grey8_left.ptr<uint8_t>(y);
        const uint8_t* gp = y > 0 ? c.grey8_left.ptr<uint8_t>(y - 1) : g;
        const uint16_t* lut = c.p2_lut.data();
        auto step = [&](int a, int b) { return lut[std::abs(a - b)]; };
        for (int t = 0; t < 4; ++t) {
          uint16_t* row = c.P2Row(t, y);
          row[-1] = row[c.width] = 0;
          if (y == c.height - 1) std::fill_n(c.P2Row(t, c.height) - 1, c.width + 2, 0);
        }
        uint16_t* h = c.P2Row(0, y);
        uint16_t* v = c.P2Row(1, y);
        uint16_t* d1 = c.P2Row(2, y);
        uint16_t* d2 = c.P2Row(3, y);
        h[0] = 0;
        for (int x = 1; x < c.width; ++x) h[x] = step(g[x], g[x - 1]);
        if (y == 0) {
          std::fill_n(v, c.width, 0);
          std::fill_n(d1, c.width, 0);
          std::fill_n(d2, c.width, 0);
        } else {
          for (int x = 0; x < c.width; ++x) v[x] = step(g[x], gp[x]);
          d1[0] = 0;
          for (int x = 1; x < c.width; ++x) d1[x] = step(g[x], gp[x - 1]);
          for (int x = 0; x + 1 < c.width; ++x) d2[x] = step(g[x], gp[x + 1]);
          d2[c.width - 1] = 0;
        }
      }
      for (int p = 0; p < c.nplanes; ++p) {
        uint8_t* row = planes_r + (static_cast<size_t>(y) * c.nplanes + p) * c.rev_span;  // j = rev_jmin
        uint8_t* j0 = row - c.rev_jmin;
        const uint8_t* src = right_row.data() + static_cast<size_t>(p) * c.plane_stride;
        std::memset(row, 0, j0 - row);
        std::reverse_copy(src, src + c.width, j0);
        std::memset(j0 + c.width, 0, static_cast<size_t>(c.rev_span + c.rev_jmin - c.width));
      }
    });
  }
  c.planes_left = planes_l;
  c.planes_right_rev = planes_r;

  int paths_a, paths_b;
  if (o.paths == 8) {
    paths_a = sgm::kPathRight | sgm::kPathVert | sgm::kPathDiagA | sgm::kPathDiagB;
    paths_b = sgm::kPathLeft | sgm::kPathVert | sgm::kPathDiagA | sgm::kPathDiagB;
  } else if (o.paths == 5) {
    paths_a = sgm::kPathRight | sgm::kPathVert | sgm::kPathDiagA | sgm::kPathDiagB;
    paths_b = sgm::kPathLeft;
  } else {
    paths_a = sgm::kPathRight | sgm::kPathVert;
    paths_b = sgm::kPathLeft | sgm::kPathVert;
  }

  cv::Mat disparity(c.height, c.width, CV_32FC1), confidence;  // confidence only when asked for
  if (outputs & kStereoConfidence) confidence.create(c.height, c.width, CV_32FC1);
  const std::vector<sgm::Strip> strips = sgm::PlanStrips(c.width, c.height, c.d, o.strip_rows);
  size_t max_rows = 0;
  for (const auto& s : strips) max_rows = std::max<size_t>(max_rows, s.end - s.begin);
  uint16_t* volume = ws.volume.Get(max_rows * c.width * c.dp);
  uint8_t* cost_volume = ws.costs.Get(max_rows * c.width * c.dp + 128);
  for (const sgm::Strip& s : strips) {
    // Pass A runs top-down from the warm-up rows above the strip and stores the upper half [begin, mid); pass B
    // runs bottom-up from below it and stores the lower half [mid, end). Each then carries on into the other's
    // half, deciding those rows from its own sums plus the stored ones.
    const int mid = s.begin + (s.end - s.begin) / 2;
    Pass a(c, s.warm_begin, +1, paths_a), b(c, s.warm_end - 1, -1, paths_b);
    auto a_first = [&] {
      a.Rows(mid - s.warm_begin, s.begin, mid, 0, 0, volume, s.begin, cost_volume, nullptr, nullptr);
    };
    auto b_first = [&] { b.Rows(s.warm_end - mid, mid, s.end, 0, 0, volume, s.begin, cost_volume, nullptr, nullptr); };
    auto a_second = [&] {
      a.Rows(s.end - mid, 0, 0, mid, s.end, volume, s.begin, cost_volume, &disparity, &confidence);
    };
    auto b_second = [&] {
      b.Rows(mid - s.begin, 0, 0, s.begin, mid, volume, s.begin, cost_volume, &disparity, &confidence);
    };
    // Each pass's second part needs the other pass's first: two parallel steps, the join between them the
    // rendezvous (ParallelFor runs the two parts on two threads, or one after the other on one).
    ParallelFor(2, std::min(threads, 2), [&](int part) { part == 0 ? a_first() : b_first(); });
    ParallelFor(2, std::min(threads, 2), [&](int part) { part == 0 ? a_second() : b_second(); });
  }
  return stereo_detail::FinishResult(disparity, confidence, outputs, o);
}

std::vector<std::string> StereoSimdTargets() { return sgm::AvailableTargets(); }

}  // namespace stereorig
