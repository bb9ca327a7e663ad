// Decoding simulated speckle images: depth accuracy against the ray caster's ground truth at 1-4 m and on a
// box scene, density on the surfaces the pattern reaches, and the noise model sigma_Z = Z^2 sigma_d / (f b).
//
// sigma_d is not assumed: it is measured once per matcher on a separate calibration scene (the tilted plane
// at 2.5 m, another pattern seed and noise seed), then the prediction Z^2 sigma_d / (f b) is checked on the
// test scenes at 1, 2, 3, 4 m, on other tilts and on the box scene.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "sanitizer_scale.h"
#include "speckle_scenes.h"
#include "stereorig/depth/error_model.h"

namespace stereorig {
namespace {

using namespace speckle_test;
using test_support::FullOrSanitized;

struct Setup {
  SpeckleProjector projector;
  cv::Mat reference;
};

const Setup& Kinect(std::uint64_t seed) {
  static std::map<std::uint64_t, Setup>* cache = new std::map<std::uint64_t, Setup>();
  auto it = cache->find(seed);
  if (it == cache->end()) {
    SpecklePatternOptions p;
    p.seed = seed;
    SpeckleProjector proj(KinectIr(), kBaseline, 0.4, p);
    cv::Mat ref = SpeckleReference(proj, kZ0);
    it = cache->emplace(seed, Setup{proj, ref}).first;
  }
  return it->second;
}

SpeckleFrame Simulate(const Scene& scene, std::uint64_t pattern_seed, std::uint64_t noise_seed) {
  SpeckleRenderOptions o;
  o.noise_seed = noise_seed;
  return SimulateSpeckle(scene, Kinect(pattern_seed).projector, Rigid3d(), o);
}

SpeckleDecodeOptions Options(SpeckleMatcher m) {
  SpeckleDecodeOptions o;
  o.method = m;
  return o;
}

// sigma_d of a matcher, measured on the calibration scene.
double CalibratedSigmaD(SpeckleMatcher m) {
  const SpeckleFrame f = Simulate(TiltedPlane(2.5), 101, 202);
  const cv::Mat depth = DecodeSpeckle(f.ir, Kinect(101).reference, Geometry(), Options(m));
  return Score(depth, f, Geometry(), 1.0).disparity_rms;
}

class DecodeAtDistance : public ::testing::TestWithParam<SpeckleMatcher> {};

TEST_P(DecodeAtDistance, RmsWithinModelAndDense) {
  const SpeckleMatcher m = GetParam();
  const double sigma_d = CalibratedSigmaD(m);
  std::printf("%s: calibrated sigma_d = %.4f px\n", m == SpeckleMatcher::kBlock ? "block" : "sgm", sigma_d);
  for (double z : FullOrSanitized({1.0, 2.0, 3.0, 4.0}, {4.0})) {
    const SpeckleFrame f = Simulate(TiltedPlane(z), 7, 1000 + static_cast<int>(z));
    const cv::Mat depth = DecodeSpeckle(f.ir, Kinect(7).reference, Geometry(), Options(m));
    const DepthScore s = Score(depth, f, Geometry(), sigma_d);
    std::printf("  Z=%.0f m: rms %.5f m, model %.5f m, ratio %.3f, sigma_d %.4f px, density %.4f, false %.4f\n", z,
                s.rms, s.model_sigma, s.rms / s.model_sigma, s.disparity_rms, s.density, s.false_fraction);
    EXPECT_LE(s.rms, 1.5 * s.model_sigma) << "Z = " << z;
    EXPECT_GE(s.density, 0.95) << "Z = " << z;
  }
}

TEST_P(DecodeAtDistance, BoxSceneWithinModelAndDense) {
  const SpeckleMatcher m = GetParam();
  const double sigma_d = CalibratedSigmaD(m);
  const Scene scene = BoxScene(3.0);
  const SpeckleFrame f = Simulate(scene, 7, 77);
  ASSERT_GT(cv::countNonZero((f.lit == 0) & (f.depth == f.depth)), 2000) << "the scene must cast projector shadows";
  const cv::Mat depth = DecodeSpeckle(f.ir, Kinect(7).reference, Geometry(), Options(m));
  const DepthScore all = Score(depth, f, Geometry(), sigma_d);
  // RMS away from depth and shadow edges (a window straddling two surfaces is not the noise the model
  // describes); density over every reachable pixel, edges included.
  const cv::Mat band = EdgeBand(f);
  const DepthScore s = Score(depth, f, Geometry(), sigma_d, band);
  std::printf(
      "box scene: rms %.5f m (all reachable %.5f), model %.5f m, ratio %.3f, density %.4f, false %.4f, "
      "edge band %.1f %%\n",
      s.rms, all.rms, s.model_sigma, s.rms / s.model_sigma, all.density, all.false_fraction,
      100.0 * cv::countNonZero(band) / band.total());
  EXPECT_LE(s.rms, 1.5 * s.model_sigma);
  EXPECT_GE(all.density, 0.95);
  EXPECT_LE(all.false_fraction, 0.01);  // shadows stay holes
}

// Simulated noise against the error model: in a +-5 % depth band around each nominal distance, the measured
// sigma_Z (RMS of decoded - true depth) is within 20 % of DepthUncertainty(Z, f, b, sigma_d).
TEST_P(DecodeAtDistance, MeasuredSigmaMatchesDepthUncertainty) {
  const SpeckleMatcher m = GetParam();
  const double sigma_d = CalibratedSigmaD(m);
  for (double z : FullOrSanitized({1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0}, {4.0})) {
    const SpeckleFrame f = Simulate(TiltedPlane(z, 15.0, -8.0), 11, 3000 + static_cast<int>(10 * z));
    const cv::Mat depth = DecodeSpeckle(f.ir, Kinect(11).reference, Geometry(), Options(m));
    double se = 0.0;
    int n = 0;
    for (int y = 0; y < depth.rows; ++y)
      for (int x = 0; x < depth.cols; ++x) {
        const double zt = f.depth.at<float>(y, x), zd = depth.at<float>(y, x);
        if (!f.lit.at<uint8_t>(y, x) || !(std::abs(zt - z) <= 0.05 * z) || !std::isfinite(zd)) continue;
        se += (zd - zt) * (zd - zt);
        ++n;
      }
    ASSERT_GT(n, 5000) << "Z = " << z;
    const double measured = std::sqrt(se / n), model = DepthUncertainty(z, 580.0, kBaseline, sigma_d);
    std::printf("  Z=%.1f m: measured sigma_Z %.5f m, depth_uncertainty %.5f m, ratio %.3f (n=%d)\n", z, measured,
                model, measured / model, n);
    EXPECT_NEAR(measured / model, 1.0, 0.2) << "Z = " << z;
  }
}

// Dark surfaces and projector falloff change the gain between the IR image and the reference. The model's
// sigma_d (calibrated on a bright surface) does not cover the lower signal-to-noise ratio, so this checks the
// decoder's contrast normalization against ground truth instead: dense, and clearly more accurate than
// matching the raw intensities.
TEST_P(DecodeAtDistance, DarkSurfacesAndFalloff) {
  const SpeckleMatcher m = GetParam();
  for (double z : FullOrSanitized({1.5, 3.0}, {3.0})) {
    Scene scene;
    ScenePlane p = TiltedPlane(z).planes()[0];
    p.albedo = 0.35;
    scene.AddPlane(p);
    SpeckleRenderOptions o;
    o.falloff = true;
    o.falloff_distance = 2.0;
    o.noise_seed = 55;
    const SpeckleFrame f = SimulateSpeckle(scene, Kinect(7).projector, Rigid3d(), o);
    SpeckleDecodeOptions raw = Options(m);
    raw.normalize_window = 0;
    const DepthScore s = Score(DecodeSpeckle(f.ir, Kinect(7).reference, Geometry(), Options(m)), f, Geometry(), 1.0);
    const DepthScore r = Score(DecodeSpeckle(f.ir, Kinect(7).reference, Geometry(), raw), f, Geometry(), 1.0);
    std::printf("  dark + falloff Z=%.1f m: rms %.5f m (raw intensities %.5f m), density %.4f (raw %.4f)\n", z, s.rms,
                r.rms, s.density, r.density);
    // Raw SAD on these images mostly fails outright (density near 0); where it does decode, it is less accurate.
    EXPECT_TRUE(r.density < 0.5 || s.rms <= 0.8 * r.rms) << "Z = " << z;
    EXPECT_GE(s.density, 0.95) << "Z = " << z;
  }
}

INSTANTIATE_TEST_SUITE_P(Matchers, DecodeAtDistance, ::testing::Values(SpeckleMatcher::kBlock, SpeckleMatcher::kSGM));

}  // namespace
}  // namespace stereorig
