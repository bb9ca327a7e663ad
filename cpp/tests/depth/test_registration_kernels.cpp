// The SIMD colour-to-depth sampling (depth/registration_kernels.h) on every Highway target this CPU runs: the
// same bytes as the header's scalar definition for the samples inside a surface, zeros and a `rest` entry for
// every other sample with Z > 0, for grey, RGB and RGBA, padded rows, odd sizes and the vector tail; and no
// read outside the colour image or the z-buffer (the buffers end exactly where the image does, for ASan).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "depth/registration_kernels.h"
#include "hwy_test_targets.h"

namespace stereorig::depth_kernels {
namespace {

struct Case {
  int width, height, channels;
  std::size_t stride;
  std::vector<float> u, v, z, zbuf;
  std::vector<std::uint8_t> color;
};

// Samples on a z-buffer of a few surfaces (so most lie inside one), with edges, holes (INF and NaN), samples
// occluded by nearer surfaces, projections off the image and on its last row and column, and no-samples.
Case MakeCase(int width, int height, int channels, std::size_t pad, std::size_t samples, std::mt19937& rng) {
  Case c{width, height, channels, static_cast<std::size_t>(width) * channels + pad, {}, {}, {}, {}, {}};
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  c.zbuf.resize(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float& zb = c.zbuf[static_cast<std::size_t>(y) * width + x];
      zb = x < width / 3 ? 1.0f + 0.001f * y : (y < height / 2 ? 2.0f + 0.002f * x : 3.0f);
      const float r = unit(rng);
      if (r < 0.03f)
        zb = std::numeric_limits<float>::infinity();
      else if (r < 0.05f)
        zb = std::numeric_limits<float>::quiet_NaN();
    }
  // The image ends exactly at its last pixel: a read past it is a heap overflow under ASan.
  c.color.resize((static_cast<std::size_t>(height) - 1) * c.stride + static_cast<std::size_t>(width) * channels);
  for (auto& b : c.color) b = static_cast<std::uint8_t>(rng());
  std::uniform_real_distribution<float> ux(-1.5f, width + 0.5f), vy(-1.5f, height + 0.5f);
  for (std::size_t i = 0; i < samples; ++i) {
    float u = ux(rng), v = vy(rng);
    const float r = unit(rng);
    if (r < 0.05f)
      u = width - 1.0f - 0.5f * unit(rng);  // next to the last column
    else if (r < 0.10f)
      v = height - 1.0f - 0.5f * unit(rng);  // next to the last row
    else if (r < 0.12f)
      u = std::numeric_limits<float>::quiet_NaN();
    const int x = std::clamp(static_cast<int>(std::floor(u)), 0, width - 1);
    const int y = std::clamp(static_cast<int>(std::floor(v)), 0, height - 1);
    float z = c.zbuf[static_cast<std::size_t>(y) * width + x];
    if (!std::isfinite(z)) z = 2.0f;
    const float s = unit(rng);
    if (s < 0.05f)
      z = std::numeric_limits<float>::quiet_NaN();  // no sample
    else if (s < 0.08f)
      z = 0.0f;
    else if (s < 0.15f)
      z *= 1.5f;  // behind the surface there: occluded
    else
      z *= 1.0f + 0.01f * (unit(rng) - 0.5f);  // on it, within the tolerance
    c.u.push_back(u), c.v.push_back(v), c.z.push_back(z);
  }
  return c;
}

// The header's definition, scalar.
void Reference(const Case& c, float tol, std::vector<std::uint8_t>* out, std::vector<std::uint8_t>* valid,
               std::vector<std::uint32_t>* rest) {
  const std::size_t n = c.z.size(), C = static_cast<std::size_t>(c.channels);
  out->assign(n * C, 0), valid->assign(n, 0), rest->clear();
  for (std::size_t i = 0; i < n; ++i) {
    const float z = c.z[i], u = c.u[i], v = c.v[i];
    if (!(z > 0.0f)) continue;
    const float fx0 = std::floor(u), fy0 = std::floor(v);
    bool fast = fx0 >= 0 && fy0 >= 0 && fx0 < c.width - 1 && fy0 < c.height - 1;
    if (fast) {
      const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
      for (int k = 0; k < 4; ++k) {
        const float zb = c.zbuf[static_cast<std::size_t>(y0 + (k >> 1)) * c.width + x0 + (k & 1)];
        fast = fast && std::abs(zb - z) <= tol * z;
      }
      // The kernels leave to the general path a sample whose 8-byte reads would pass the image's last byte.
      const std::size_t reach = C == 1 ? 4 : 8;
      fast = fast &&
             (static_cast<std::size_t>(y0) + 1) * c.stride + static_cast<std::size_t>(x0) * C + reach <= c.color.size();
      if (fast) {
        const int iu = static_cast<int>(16.0f * (u - fx0) + 0.5f), iv = static_cast<int>(16.0f * (v - fy0) + 0.5f);
        const std::uint8_t* p0 = &c.color[static_cast<std::size_t>(y0) * c.stride + static_cast<std::size_t>(x0) * C];
        const std::uint8_t* p1 = p0 + c.stride;
        for (std::size_t ch = 0; ch < C; ++ch) {
          const int top = (16 - iu) * p0[ch] + iu * p0[C + ch], bottom = (16 - iu) * p1[ch] + iu * p1[C + ch];
          (*out)[i * C + ch] = static_cast<std::uint8_t>((top * (16 - iv) + bottom * iv + 128) >> 8);
        }
        (*valid)[i] = 1;
        continue;
      }
    }
    rest->push_back(static_cast<std::uint32_t>(i));
  }
}

TEST(RegistrationKernels, EveryTargetGivesTheDefinitionsBytesAndLeavesTheRestToTheGeneralPath) {
  std::mt19937 rng(11);
  const auto targets = stereorig::test_support::HighwayTargetsOfThisCpu();
  ASSERT_GE(targets.size(), 2u);
  const float tol = 0.02f;
  for (int channels : {1, 3, 4})
    for (const auto& [w, h, pad, samples] : {std::tuple{37, 23, 0, 1001}, std::tuple{64, 48, 5, 4096},
                                             std::tuple{5, 4, 0, 67}, std::tuple{160, 120, 3, 19200}}) {
      const Case c = MakeCase(w, h, channels, static_cast<std::size_t>(pad), static_cast<std::size_t>(samples), rng);
      std::vector<std::uint8_t> want_out, want_valid;
      std::vector<std::uint32_t> want_rest;
      Reference(c, tol, &want_out, &want_valid, &want_rest);
      const std::size_t coloured = static_cast<std::size_t>(std::count(want_valid.begin(), want_valid.end(), 1));
      if (samples >= 1000) {
        ASSERT_GT(coloured, c.z.size() / 2) << "the case should put most samples inside a surface";
        ASSERT_GT(want_rest.size(), c.z.size() / 20) << "and leave some to the general path";
      }
      for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        SurfaceSamples s;
        s.u = c.u.data(), s.v = c.v.data(), s.z = c.z.data(), s.count = c.z.size();
        s.zbuf = c.zbuf.data(), s.width = c.width, s.height = c.height, s.tolerance = tol;
        s.color = c.color.data(), s.stride = c.stride, s.channels = channels;
        std::vector<std::uint8_t> out(c.z.size() * channels, 0xAB), valid(c.z.size(), 0xAB);
        std::vector<std::uint32_t> rest(c.z.size());
        std::size_t assigned = 0;
        const std::size_t in_rest = SampleSurfaceColors(s, out.data(), valid.data(), rest.data(), &assigned);
        // A requested target this build has no code for runs the next one down (EMU128: the scalar one).
        const std::int64_t ran = SampleSurfaceColorsTarget();
        const std::string where = std::string(hwy::TargetName(ran)) + " " + std::to_string(w) + "x" +
                                  std::to_string(h) + " channels " + std::to_string(channels);
        rest.resize(in_rest);
        if (ran == HWY_SCALAR) {  // the portable target leaves every sample to the general path
          std::vector<std::uint32_t> all;
          for (std::size_t i = 0; i < c.z.size(); ++i)
            if (c.z[i] > 0.0f) all.push_back(static_cast<std::uint32_t>(i));
          EXPECT_EQ(assigned, 0u) << where;
          EXPECT_EQ(rest, all) << where;
          EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](std::uint8_t b) { return b == 0; })) << where;
          EXPECT_TRUE(std::all_of(valid.begin(), valid.end(), [](std::uint8_t b) { return b == 0; })) << where;
          continue;
        }
        for (std::size_t i = 0; i < valid.size(); ++i) {
          if (valid[i] != want_valid[i]) {
            ADD_FAILURE() << where << ": sample " << i << " (u " << c.u[i] << ", v " << c.v[i] << ", z " << c.z[i]
                          << ") coloured " << int(valid[i]) << ", expected " << int(want_valid[i]);
            break;
          }
        }
        EXPECT_EQ(assigned, coloured) << where;
        EXPECT_EQ(out, want_out) << where;
        EXPECT_EQ(valid, want_valid) << where;
        EXPECT_EQ(rest, want_rest) << where;
      }
      hwy::SetSupportedTargetsForTest(0);
    }
}

}  // namespace
}  // namespace stereorig::depth_kernels
