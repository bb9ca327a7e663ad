#pragma once
// The Highway targets this CPU runs, one bit each, for tests that run a SIMD kernel on every one of them
// (hwy::SetSupportedTargetsForTest(target), then hwy::SetSupportedTargetsForTest(0) to restore).
#include <hwy/targets.h>

#include <cstdint>
#include <vector>

namespace stereorig::test_support {

inline std::vector<std::int64_t> HighwayTargetsOfThisCpu() {
  std::vector<std::int64_t> targets;
  // Unsigned: Highway's targets use the top bit too (a signed shift into it is undefined behaviour).
  const std::uint64_t supported = static_cast<std::uint64_t>(hwy::SupportedTargets());
  for (int i = 0; i < 64; ++i) {
    const std::uint64_t bit = std::uint64_t{1} << i;
    if (supported & bit) targets.push_back(static_cast<std::int64_t>(bit));
  }
  return targets;
}

}  // namespace stereorig::test_support
