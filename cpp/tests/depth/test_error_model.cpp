// The depth error model against a Monte Carlo of disparity noise through Z = f b / d (independent of the
// first-order formula) and against the exact spacing of quantized depth levels.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "stereorig/core/error.h"
#include "stereorig/depth/error_model.h"

namespace stereorig {
namespace {

TEST(DepthErrorModel, SigmaMatchesMonteCarloWithin5PercentOver1To4m) {
  const double f = 580.0, b = 0.075, sigma_d = 0.1;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, sigma_d);
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    const double d = f * b / z;
    double sum = 0, sq = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double zi = f * b / (d + noise(rng));
      sum += zi, sq += zi * zi;
    }
    const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
    EXPECT_NEAR(DepthUncertainty(z, f, b, sigma_d) / sd, 1.0, 0.05) << z;
  }
  // Khoshelham's normalization: sigma in raw units (1/8 px) with m = 1/8 is the same error.
  EXPECT_NEAR(DepthUncertainty(3.0, f, b, 0.8, 0.125), DepthUncertainty(3.0, f, b, 0.1), 1e-12);
}

TEST(DepthErrorModel, QuantizationStepIsTheSpacingOfDepthLevels) {
  const double f = 580.0, b = 0.075, q = 0.125;
  for (double z : {0.8, 2.0, 4.5}) {
    // The levels around z: Z_k = f b / (k q); their spacing near z, to first order.
    const double k = std::round(f * b / (z * q));
    const double spacing = f * b / ((k - 0.5) * q) - f * b / ((k + 0.5) * q);
    const double zk = f * b / (k * q);
    EXPECT_NEAR(DepthQuantizationStep(zk, f, b, q) / spacing, 1.0, 1e-3) << z;
  }
  EXPECT_NEAR(DepthQuantizationStep(5.0, 580, 0.075, 0.125), 0.0718, 1e-4);  // ~7 cm at 5 m (Kinect)
}

TEST(DepthErrorModel, MapsAndTotalSigma) {
  DepthErrorModel m;
  std::vector<std::uint16_t> mm = {0, 1000, 2000, 4000};
  std::vector<float> s(4), q(4);
  DepthUncertaintyMap(DepthView::Uint16(mm.data(), 2, 2), m, s.data(), q.data());
  EXPECT_TRUE(std::isnan(s[0]) && std::isnan(q[0]));
  for (int i = 1; i < 4; ++i) {
    EXPECT_NEAR(s[i], m.Sigma(mm[i] / 1000.0), 1e-7);
    EXPECT_NEAR(q[i], m.QuantizationStep(mm[i] / 1000.0), 1e-7);
  }
  // Noise plus quantization (sigma_d of a step dithers the quantizer): Monte Carlo of rounded disparities.
  DepthErrorModel k{580, 0.075, 0.125, 0.125};
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, k.sigma_disparity);
  std::uniform_real_distribution<double> phase(-0.5, 0.5);
  for (double z : {1.0, 2.5, 4.0}) {
    double sq = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double d = 580 * 0.075 / z + phase(rng) * k.disparity_step;  // random position between levels
      const double dq = std::round((d + noise(rng)) / k.disparity_step) * k.disparity_step;
      const double e = 580 * 0.075 / dq - 580 * 0.075 / d;
      sq += e * e;
    }
    EXPECT_NEAR(k.TotalSigma(z) / std::sqrt(sq / n), 1.0, 0.2) << z;
  }
  EXPECT_THROW(DepthUncertainty(-1.0, 580, 0.075, 0.1), InvalidArgument);
  EXPECT_THROW(DepthUncertainty(1.0, 580, 0.0, 0.1), InvalidArgument);
  EXPECT_THROW((DepthErrorModel{580, 0.075, -1, 0}.Validate()), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
