// Semi-global matching: census cost, path aggregation in two passes (top-down and bottom-up) over strips of
// rows, winner-take-all and the shared post-processing.
#include "stereorig/stereo/sgm.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "stereo/match_common.h"
#include "stereo/sgm/kernels.h"
#include "stereo/sgm/strips.h"
#include "stereorig/core/error.h"

namespace stereorig {

using stereo_detail::RoundUp;

namespace {

template <typename T>
using Buffer = std::vector<T>;

// Uninitialised storage that only grows: no page faults or clearing of large buffers on every frame.
template <typename T>
class RawBuffer {
 public:
  T* Get(size_t n) {
    if (n > size_) {
      data_.reset(new T[n]);
      size_ = n;
    }
    return data_.get();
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
          "census", "expected odd width and height with 2 <= width * height <= 65 (e.g. 9x7, 5x5), got " +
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
  Require(o.p2_gradient >= 0 && o.p2_gradient <= 255, "p2_gradient",
          "expected 0..255 (0 = constant P2), got " + std::to_string(o.p2_gradient));
}

// Everything a pass needs, shared read-only by both passes of a strip.
struct Context {
  const sgm::Kernels* k;
  const StereoSGMOptions* o;
  int width, height, d, dp, nplanes, plane_stride;
  uint8_t invalid_cost;
  const uint8_t* planes_left;   // nplanes planes of height x plane_stride
  const uint8_t* planes_right;
  cv::Mat grey8_left, grey8_right;
  Buffer<uint16_t> pad_mask, p2_lut;
  const uint8_t* Plane(const uint8_t* b, int p, int y) const {
    return b + (static_cast<size_t>(p) * height + y) * plane_stride;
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

// One pass over rows [first, last] (inclusive, either order). Rows in [store_lo, store_hi) write their sums
// into volume row (y - store_lo); other rows only warm the paths up.
void RunPass(const Context& c, int first, int last, int paths, int store_lo, int store_hi, uint16_t* volume) {
  const int w = c.width, dp = c.dp;
  const size_t ls = static_cast<size_t>(dp) + 2;
  const int step = last >= first ? 1 : -1;
  // Right planes reversed, indices j in [jmin, jmax).
  const int jmin = std::min(0, c.o->min_disparity);
  const int jmax = std::max(w, w + c.o->min_disparity + dp) + 64;
  const int span = jmax - jmin;
  Buffer<uint8_t> rrev(static_cast<size_t>(c.nplanes) * span, 0);
  std::vector<const uint8_t*> rrev_ptr(c.nplanes), left_ptr(c.nplanes);
  for (int p = 0; p < c.nplanes; ++p) rrev_ptr[p] = rrev.data() + static_cast<size_t>(p) * span - jmin;
  Buffer<uint8_t> cost(static_cast<size_t>(w) * dp + 64);
  Buffer<uint16_t> scratch_sum(static_cast<size_t>(w) * dp);
  Buffer<uint16_t> rows(6 * static_cast<size_t>(w) * ls, sgm::kInf), mins(6 * static_cast<size_t>(w), 0);
  Buffer<uint16_t> h_buf(2 * ls + 32, sgm::kInf), zeros(ls, 0);
  sgm::PassRowArgs a{};
  a.width = w;
  a.dp = dp;
  a.d = c.d;
  a.pad_mask = c.pad_mask.data();
  a.p1 = static_cast<uint16_t>(c.o->p1);
  a.p2_lut = c.p2_lut.data();
  a.paths = paths;
  a.h_buf = stereo_detail::Align64(h_buf.data());
  a.zeros = zeros.data() + 1;
  for (int r = 0; r < 3; ++r) {
    a.rows[r].prev_l = rows.data() + (2 * r) * w * ls;
    a.rows[r].cur_l = rows.data() + (2 * r + 1) * w * ls;
    a.rows[r].prev_min = mins.data() + (2 * r) * w;
    a.rows[r].cur_min = mins.data() + (2 * r + 1) * w;
  }
  for (int y = first;; y += step) {
    for (int p = 0; p < c.nplanes; ++p) {
      const uint8_t* src = c.Plane(c.planes_right, p, y);
      uint8_t* dst = rrev.data() + static_cast<size_t>(p) * span - jmin;
      for (int j = 0; j < w; ++j) dst[j] = src[w - 1 - j];
      left_ptr[p] = c.Plane(c.planes_left, p, y);
    }
    c.k->cost_row(left_ptr.data(), rrev_ptr.data(), c.nplanes, w, c.o->min_disparity, c.d, dp, c.invalid_cost,
                  cost.data());
    IntensityMix(c, y, cost.data());
    a.cost = cost.data();
    a.grey = c.grey8_left.ptr<uint8_t>(y);
    a.first_row = y == first;
    a.grey_prev = a.first_row ? a.grey : c.grey8_left.ptr<uint8_t>(y - step);
    const bool store = y >= store_lo && y < store_hi;
    a.sum = store ? volume + static_cast<size_t>(y - store_lo) * w * dp : scratch_sum.data();
    c.k->pass_row(a);
    for (auto& r : a.rows) {
      std::swap(r.prev_l, r.cur_l);
      std::swap(r.prev_min, r.cur_min);
    }
    if (y == last) break;
  }
}

}  // namespace

struct StereoSGM::Workspace {
  std::mutex mutex;
  RawBuffer<uint8_t> planes_left, planes_right;
  RawBuffer<uint16_t> volume_a, volume_b;
};

StereoSGM::StereoSGM(const StereoSGMOptions& options)
    : options_(options), workspace_(std::make_shared<Workspace>()) {
  CheckSgmOptions(options_);
}

cv::Mat StereoSGM::Compute(const cv::Mat& left, const cv::Mat& right) const { return Compute(left, right, 0).disparity; }

StereoResult StereoSGM::Compute(const cv::Mat& left, const cv::Mat& right, int outputs) const {
  const StereoSGMOptions& o = options_;
  stereo_detail::CheckPair(left, right, o);
  Require(o.census_width <= left.cols && o.census_height <= left.rows, "census",
          "window " + std::to_string(o.census_width) + "x" + std::to_string(o.census_height) +
              " is larger than the image (" + std::to_string(left.cols) + "x" + std::to_string(left.rows) + ")");
  const int threads = stereo_detail::ThreadCount(o.num_threads);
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

  const cv::Mat g16l = stereo_detail::ToGrey16(left), g16r = stereo_detail::ToGrey16(right);
  const int shift = stereo_detail::Grey8Shift(g16l, g16r, left.depth());
  c.grey8_left = stereo_detail::ToGrey8(g16l, shift);
  c.grey8_right = stereo_detail::ToGrey8(g16r, shift);
  c.pad_mask.assign(c.dp, 0);
  for (int i = c.d; i < c.dp; ++i) c.pad_mask[i] = sgm::kInf;
  c.p2_lut.resize(256);
  for (int g = 0; g < 256; ++g)
    c.p2_lut[g] = static_cast<uint16_t>(
        o.p2_gradient > 0 ? std::max(o.p1, o.p2 * o.p2_gradient / (o.p2_gradient + g)) : o.p2);

  // The workspace of this matcher, or a private one while another thread uses it.
  std::unique_lock<std::mutex> lock(workspace_->mutex, std::try_to_lock);
  std::unique_ptr<Workspace> own;
  Workspace& ws = lock.owns_lock() ? *workspace_ : *(own = std::make_unique<Workspace>());

  // Census planes of both images (rows in parallel), from grey copies padded by replication.
  const size_t plane_bytes = static_cast<size_t>(c.nplanes) * c.height * c.plane_stride;
  uint8_t* planes_l = ws.planes_left.Get(plane_bytes);
  uint8_t* planes_r = ws.planes_right.Get(plane_bytes);
  {
    const int rx = o.census_width / 2, ry = o.census_height / 2;
    cv::Mat pl, pr;
    cv::copyMakeBorder(g16l, pl, ry, ry, rx, rx + 64, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(g16r, pr, ry, ry, rx, rx + 64, cv::BORDER_REPLICATE);
    stereo_detail::ParallelFor(c.height, threads, [&](int y) {
      for (int side = 0; side < 2; ++side) {
        const cv::Mat& padded = side ? pr : pl;
        uint8_t* planes = side ? planes_r : planes_l;
        std::vector<const uint16_t*> rows(o.census_height);
        for (int i = 0; i < o.census_height; ++i) rows[i] = padded.ptr<uint16_t>(y + i) + rx;
        std::vector<uint8_t*> out(c.nplanes);
        for (int p = 0; p < c.nplanes; ++p) out[p] = planes + (static_cast<size_t>(p) * c.height + y) * c.plane_stride;
        c.k->census_row(rows.data(), c.width, o.census_width, o.census_height, out.data());
      }
    });
  }
  c.planes_left = planes_l;
  c.planes_right = planes_r;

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

  cv::Mat disparity(c.height, c.width, CV_32FC1), confidence(c.height, c.width, CV_32FC1);
  const std::vector<sgm::Strip> strips = sgm::PlanStrips(c.width, c.height, c.d);
  size_t max_rows = 0;
  for (const auto& s : strips) max_rows = std::max<size_t>(max_rows, s.end - s.begin);
  uint16_t* vol_a = ws.volume_a.Get(max_rows * c.width * c.dp);
  uint16_t* vol_b = ws.volume_b.Get(max_rows * c.width * c.dp);
  for (const sgm::Strip& s : strips) {
    // Pass A runs top-down from the warm-up row above the strip, pass B bottom-up from the one below.
    auto pass_a = [&] { RunPass(c, s.warm_begin, s.end - 1, paths_a, s.begin, s.end, vol_a); };
    auto pass_b = [&] { RunPass(c, s.warm_end - 1, s.begin, paths_b, s.begin, s.end, vol_b); };
    if (threads >= 2) {
      std::exception_ptr error;
      std::thread tb([&] {
        try {
          pass_b();
        } catch (...) {
          error = std::current_exception();
        }
      });
      pass_a();
      tb.join();
      if (error) std::rethrow_exception(error);
    } else {
      pass_a();
      pass_b();
    }
    const int nrows = s.end - s.begin;
    const int chunk = 8;  // rows per task: amortises the scratch buffers
    stereo_detail::ParallelFor((nrows + chunk - 1) / chunk, threads, [&](int task) {
      Buffer<uint16_t> total(3 * static_cast<size_t>(c.dp) + 32);
      uint16_t* tscratch = stereo_detail::Align64(total.data());
      Buffer<uint32_t> rscratch(static_cast<size_t>(c.width) + c.dp);
      Buffer<sgm::WtaPixel> wta(c.width);
      Buffer<int16_t> right_best(c.width);
      for (int r = task * chunk; r < std::min(nrows, (task + 1) * chunk); ++r) {
        const size_t off = static_cast<size_t>(r) * c.width * c.dp;
        c.k->wta_row(vol_a + off, vol_b + off, c.width, o.min_disparity, c.d, c.dp, tscratch, rscratch.data(),
                     wta.data(), right_best.data());
        const int y = s.begin + r;
        stereo_detail::FinalizeRow(wta.data(), right_best.data(), c.width, y, c.grey8_left, c.grey8_right, o,
                                   disparity.ptr<float>(y), confidence.ptr<float>(y));
      }
    });
  }
  return stereo_detail::FinishResult(disparity, confidence, outputs, o);
}

std::vector<std::string> StereoSimdTargets() { return sgm::AvailableTargets(); }

}  // namespace stereorig
