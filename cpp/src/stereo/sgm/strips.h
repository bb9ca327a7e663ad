#pragma once
// Strips of rows that bound the memory of the aggregation: each strip keeps one 16-bit sum volume of its own
// rows only; its vertical and diagonal paths start kWarmRows beyond it so they arrive settled. The plan
// depends on the image size and disparity count only (not on threads or SIMD), so results do not either.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace stereorig::sgm {

struct Strip {
  int begin, end;            // output rows [begin, end)
  int warm_begin, warm_end;  // rows the passes run over: [warm_begin, warm_end)
};

constexpr int kWarmRows = 48;
constexpr size_t kVolumeBudget = size_t(1) << 30;  // bytes for the sum volume of a strip

// strip_rows > 0 asks for strips of (about) that many rows instead of the budget's.
inline std::vector<Strip> PlanStrips(int width, int height, int num_disparities, int strip_rows = 0) {
  const size_t dp = (static_cast<size_t>(num_disparities) + 63) / 64 * 64;  // the widest SIMD padding
  const size_t row_bytes = static_cast<size_t>(width) * dp * sizeof(unsigned short);
  const int rows = strip_rows > 0 ? strip_rows : static_cast<int>(std::max<size_t>(64, kVolumeBudget / row_bytes));
  const int count = (height + rows - 1) / rows;
  const int per = (height + count - 1) / count;  // even strips
  std::vector<Strip> strips;
  for (int b = 0; b < height; b += per) {
    const int e = std::min(height, b + per);
    strips.push_back({b, e, std::max(0, b - kWarmRows), std::min(height, e + kWarmRows)});
  }
  return strips;
}

}  // namespace stereorig::sgm
