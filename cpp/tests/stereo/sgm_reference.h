#pragma once
// Plain scalar implementations of stereorig's SGM and block matcher, written from the algorithms' definitions
// (no SIMD, no strips, no fused passes, full volumes), for exact comparison with the fast matchers on small
// images. Block matcher: sum of |L - R| over a square window, image borders replicated (on both images).
// Covers: census (clamped window, neighbour < centre), Hamming cost (census bits where no match is possible),
// optional intensity term, path aggregation
//   L_r(p, d) = C(p, d) + min(L_r(p-r, d), L_r(p-r, d±1) + P1, min_k L_r(p-r, k) + P2') - min_k L_r(p-r, k)
// (L_r = C where p - r is outside the image; d outside [0, D) is +inf), P2' from the intensity step,
// winner-take-all, uniqueness, left-right check and the sub-pixel step (one Gauss-Newton step on 5x3
// intensity differences, a parabola through the costs when that moves by more than 1 px or has no gradient).
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "stereorig/stereo/sgm.h"

namespace stereorig::reference {

// Sub-pixel offset of disparity d at (x, y): one Gauss-Newton step on 5x3 intensity differences with the
// symmetric five-point gradient, or NaN without gradient.
inline float GaussNewtonOffset(const cv::Mat& left, const cv::Mat& right, int x, int y, int d) {
  auto L = [&](int v, int u) {
    return static_cast<int>(left.at<uint8_t>(std::clamp(v, 0, left.rows - 1), std::clamp(u, 0, left.cols - 1)));
  };
  auto R = [&](int v, int u) {
    return static_cast<int>(right.at<uint8_t>(std::clamp(v, 0, left.rows - 1), std::clamp(u, 0, left.cols - 1)));
  };
  long num = 0, den = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int v = y + dy, u = x + dx, ur = u - d;
      const int gl = 8 * (L(v, u + 1) - L(v, u - 1)) - (L(v, u + 2) - L(v, u - 2));
      const int gr = 8 * (R(v, ur + 1) - R(v, ur - 1)) - (R(v, ur + 2) - R(v, ur - 2));
      const int g = gl + gr, e = L(v, u) - R(v, ur);
      num += e * g;
      den += g * g;
    }
  if (den == 0) return NAN;
  return static_cast<float>(-24.0 * static_cast<double>(num) / static_cast<double>(den));
}

// Winner-take-all and post-processing from a cost volume S (pixel-major, D costs per pixel; costs at
// impossible disparities are ignored): uniqueness, left-right check, sub-pixel step. NaN = invalid.
inline cv::Mat ReferenceWinners(const cv::Mat& left, const cv::Mat& right, const StereoMatchOptions& o,
                                const std::vector<long>& S) {
  const int w = left.cols, h = left.rows, D = o.num_disparities, dmin = o.min_disparity;
  auto idx = [&](int x, int y, int d) { return (static_cast<size_t>(y) * w + x) * D + d; };
  auto possible = [&](int x, int d) { return x - dmin - d >= 0 && x - dmin - d <= w - 1; };
  const long big = std::numeric_limits<long>::max();
  cv::Mat out(h, w, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < h; ++y) {
    auto T = [&](int x, int d) { return possible(x, d) ? S[idx(x, y, d)] : big; };
    std::vector<int> rbest(w, -1);
    for (int xr = 0; xr < w; ++xr) {
      long m = big;
      for (int d = 0; d < D; ++d) {
        const int x = xr + dmin + d;
        if (x < 0 || x >= w || T(x, d) >= m) continue;
        m = T(x, d);
        rbest[xr] = d;
      }
    }
    for (int x = 0; x < w; ++x) {
      long m = big;
      int best = -1;
      for (int d = 0; d < D; ++d)
        if (T(x, d) < m) m = T(x, d), best = d;
      if (best < 0) continue;
      long second = big;
      for (int d = 0; d < D; ++d)
        if (std::abs(d - best) > 1) second = std::min(second, T(x, d));
      if (o.uniqueness > 0 && second != big && second * (1.0 - o.uniqueness) < m) continue;
      if (o.lr_check >= 0) {
        const int rb = rbest[x - dmin - best];
        if (rb < 0 || std::abs(rb - best) > o.lr_check) continue;
      }
      float d = static_cast<float>(dmin + best);
      const long before = best > 0 ? T(x, best - 1) : big, after = best + 1 < D ? T(x, best + 1) : big;
      if (o.subpixel && before != big && after != big) {
        const float gn = GaussNewtonOffset(left, right, x, y, dmin + best);
        const long rise = before + after - 2 * m;
        if (std::abs(gn) <= 1.f)
          d += gn;
        else if (rise > 0)
          d += 0.5f * static_cast<float>(before - after) / static_cast<float>(rise);
      }
      out.at<float>(y, x) = d;
    }
  }
  return out;
}

// grey: CV_8UC1 left and right. Returns CV_32F, NaN invalid (before speckle filter and filling).
inline cv::Mat ReferenceSGM(const cv::Mat& left, const cv::Mat& right, const StereoSGMOptions& o) {
  const int w = left.cols, h = left.rows, D = o.num_disparities, dmin = o.min_disparity;
  const int cw = o.census_width, ch = o.census_height, nbits = cw * ch - 1;
  auto census = [&](const cv::Mat& img) {
    std::vector<uint64_t> c(static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        uint64_t bits = 0;
        const int centre = img.at<uint8_t>(y, x);
        for (int dy = -ch / 2; dy <= ch / 2; ++dy)
          for (int dx = -cw / 2; dx <= cw / 2; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const int v = img.at<uint8_t>(std::clamp(y + dy, 0, h - 1), std::clamp(x + dx, 0, w - 1));
            bits = (bits << 1) | (v < centre ? 1u : 0u);
          }
        c[static_cast<size_t>(y) * w + x] = bits;
      }
    return c;
  };
  const auto cl = census(left), cr = census(right);
  const int cmax = nbits + (o.intensity_truncation * o.intensity_weight) / 16;
  auto idx = [&](int x, int y, int d) { return (static_cast<size_t>(y) * w + x) * D + d; };
  auto possible = [&](int x, int d) { return x - dmin - d >= 0 && x - dmin - d <= w - 1; };
  std::vector<int> C(static_cast<size_t>(w) * h * D);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < D; ++d) {
        if (!possible(x, d)) {
          C[idx(x, y, d)] = cmax;
          continue;
        }
        const int xr = x - dmin - d;
        int c = __builtin_popcountll(cl[static_cast<size_t>(y) * w + x] ^ cr[static_cast<size_t>(y) * w + xr]);
        const int di = std::abs(left.at<uint8_t>(y, x) - right.at<uint8_t>(y, xr));
        c += (std::min(di, o.intensity_truncation) * o.intensity_weight) / 16;
        C[idx(x, y, d)] = c;
      }
  auto p2_for = [&](int g0, int g1) {
    const int g = std::abs(g0 - g1);
    return o.p2_gradient > 0 ? std::max(o.p1, o.p2 * o.p2_gradient / (o.p2_gradient + g)) : o.p2;
  };
  // Directions as (dx, dy): the previous pixel of p on the path is p - (dx, dy).
  std::vector<std::pair<int, int>> dirs = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  if (o.paths == 5) dirs = {{1, 0}, {-1, 0}, {0, 1}, {1, 1}, {-1, 1}};
  if (o.paths == 8) dirs = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  std::vector<long> S(C.size(), 0);
  std::vector<int> L(C.size());
  const int inf = std::numeric_limits<int>::max() / 4;
  for (auto [dx, dy] : dirs) {
    // Visit pixels so that p - (dx, dy) comes first.
    for (int yi = 0; yi < h; ++yi) {
      const int y = dy >= 0 ? yi : h - 1 - yi;
      for (int xi = 0; xi < w; ++xi) {
        const int x = dx >= 0 ? xi : w - 1 - xi;
        const int px = x - dx, py = y - dy;
        if (px < 0 || px >= w || py < 0 || py >= h) {
          for (int d = 0; d < D; ++d) L[idx(x, y, d)] = C[idx(x, y, d)];
        } else {
          int mprev = inf;
          for (int d = 0; d < D; ++d) mprev = std::min(mprev, L[idx(px, py, d)]);
          const int p2 = p2_for(left.at<uint8_t>(y, x), left.at<uint8_t>(py, px));
          for (int d = 0; d < D; ++d) {
            int best = L[idx(px, py, d)];
            if (d > 0) best = std::min(best, L[idx(px, py, d - 1)] + o.p1);
            if (d + 1 < D) best = std::min(best, L[idx(px, py, d + 1)] + o.p1);
            best = std::min(best, mprev + p2);
            L[idx(x, y, d)] = C[idx(x, y, d)] + best - mprev;
          }
        }
        for (int d = 0; d < D; ++d) S[idx(x, y, d)] += L[idx(x, y, d)];
      }
    }
  }
  return ReferenceWinners(left, right, o, S);
}

// grey: CV_8UC1 left and right. Returns CV_32F, NaN invalid (before speckle filter and filling).
inline cv::Mat ReferenceBlock(const cv::Mat& left, const cv::Mat& right, const StereoBlockOptions& o) {
  const int w = left.cols, h = left.rows, D = o.num_disparities, dmin = o.min_disparity, r = o.block_size / 2;
  auto at = [&](const cv::Mat& m, int y, int x) {
    return static_cast<int>(m.at<uint8_t>(std::clamp(y, 0, h - 1), std::clamp(x, 0, w - 1)));
  };
  std::vector<long> S(static_cast<size_t>(w) * h * D, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < D; ++d) {
        const int xr = x - dmin - d;
        if (xr < 0 || xr > w - 1) continue;  // impossible: never selected
        long sad = 0;
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) sad += std::abs(at(left, y + dy, x + dx) - at(right, y + dy, xr + dx));
        S[(static_cast<size_t>(y) * w + x) * D + d] = sad;
      }
  return ReferenceWinners(left, right, o, S);
}

}  // namespace stereorig::reference
