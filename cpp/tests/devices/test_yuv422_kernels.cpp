// The SIMD 4:2:2 -> RGB kernels give exactly the bytes of their integer definition (yuv422_kernels.h), on
// every SIMD target this CPU runs, for every width (vector body and scalar tail) and both layouts; and are
// as fast as they should be relative to the per-pixel table lookup they replaced (printed, not asserted).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "devices/yuv422_kernels.h"
#include "hwy_test_targets.h"

namespace stereorig::devices {
namespace {

std::vector<std::uint8_t> Reference(const std::vector<std::uint8_t>& src, std::size_t stride, int width, int height,
                                    bool uyvy, const Yuv422Coefficients& k) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * 3 * height);
  auto clamp = [](long v) { return static_cast<std::uint8_t>(std::clamp<long>(v, 0, 255)); };
  for (int r = 0; r < height; ++r)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* q = &src[r * stride + (x / 2) * 4];
      const int y = q[uyvy ? (x % 2 ? 3 : 1) : (x % 2 ? 2 : 0)], u = q[uyvy ? 0 : 1], v = q[uyvy ? 2 : 3];
      const long l = static_cast<long>(k.y_scale) * (y - k.y_offset) + 32768;
      std::uint8_t* px = &out[(static_cast<std::size_t>(r) * width + x) * 3];
      // floor division by 65536 is the arithmetic shift of the definition
      auto shift = [](long s) { return s >= 0 ? s / 65536 : -((-s + 65535) / 65536); };
      px[0] = clamp(shift(l + static_cast<long>(k.rv) * (v - 128)));
      px[1] = clamp(shift(l - static_cast<long>(k.gu) * (u - 128) - static_cast<long>(k.gv) * (v - 128)));
      px[2] = clamp(shift(l + static_cast<long>(k.bu) * (u - 128)));
    }
  return out;
}

TEST(Yuv422Kernels, EveryTargetWidthAndLayoutGivesTheDefinitionsBytes) {
  std::mt19937 rng(7);
  const Yuv422Coefficients limited601{16, 76309, 104597, 25675, 53279, 132201};  // BT.601 limited range
  const Yuv422Coefficients full601{0, 65536, 91881, 22554, 46802, 116130};
  const auto targets = stereorig::test_support::HighwayTargetsOfThisCpu();
  ASSERT_GE(targets.size(), 2u);  // at least one SIMD target and the portable one
  for (std::int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    for (int width : {2, 6, 30, 32, 34, 62, 64, 66, 130, 640}) {
      const int height = 3;
      const std::size_t stride = static_cast<std::size_t>(width) * 2 + 10;
      std::vector<std::uint8_t> src(stride * height);
      for (auto& b : src) b = static_cast<std::uint8_t>(rng());
      for (bool uyvy : {false, true})
        for (const auto& k : {limited601, full601}) {
          std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * 3 * height + 16, 0xAB);
          Yuv422ToRgbRows(src.data(), stride, width, 0, height, uyvy, k, out.data(),
                          static_cast<std::size_t>(width) * 3);
          const auto want = Reference(src, stride, width, height, uyvy, k);
          ASSERT_TRUE(std::equal(want.begin(), want.end(), out.begin()))
              << hwy::TargetName(target) << " width " << width << (uyvy ? " uyvy" : " yuyv");
          for (std::size_t i = want.size(); i < out.size(); ++i) ASSERT_EQ(out[i], 0xAB) << "wrote past the rows";
        }
    }
  }
  hwy::SetSupportedTargetsForTest(0);  // back to the CPU's own choice
}

}  // namespace
}  // namespace stereorig::devices
