#pragma once
// Small robust statistics the calibrations share.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace stereorig {

// The median of `values` (the upper one of an even count); 0 for none. Takes a copy: nth_element reorders it.
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace stereorig
