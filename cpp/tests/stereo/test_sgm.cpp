// SGM and block matcher: exact agreement with a plain scalar reference, identical output for every thread
// count and SIMD level, sub-pixel accuracy on synthetic pairs, ground-truth accuracy on Middlebury pairs
// (against OpenCV's StereoSGBM on the same data), and argument checks.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "sanitizer_scale.h"
#include "sgm_reference.h"
#include "stereo_eval.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/sgm.h"

namespace stereorig {
namespace {

// A smooth random texture (blurred noise at two scales), values 0..255 as float.
cv::Mat Texture(int w, int h, unsigned seed) {
  cv::Mat a(h, w, CV_32F), b(h, w, CV_32F);
  cv::RNG rng(seed);
  rng.fill(a, cv::RNG::UNIFORM, 0, 255);
  rng.fill(b, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(a, a, cv::Size(), 1.0);
  cv::GaussianBlur(b, b, cv::Size(), 4.0);
  cv::Mat t = 0.5 * a + 0.5 * b;
  cv::normalize(t, t, 10, 245, cv::NORM_MINMAX);
  return t;
}

// Left image of a scene whose right image is `tex`: left(x, y) = tex(x - disparity(x, y), y), cubic.
cv::Mat LeftFromRight(const cv::Mat& tex, const cv::Mat& disparity) {
  cv::Mat mx(tex.size(), CV_32F), my(tex.size(), CV_32F);
  for (int y = 0; y < tex.rows; ++y)
    for (int x = 0; x < tex.cols; ++x) {
      mx.at<float>(y, x) = static_cast<float>(x) - disparity.at<float>(y, x);
      my.at<float>(y, x) = static_cast<float>(y);
    }
  cv::Mat out;
  cv::remap(tex, out, mx, my, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

cv::Mat To8U(const cv::Mat& f) {
  cv::Mat u;
  f.convertTo(u, CV_8U);
  return u;
}

// Bitwise equality of two float maps (NaN == NaN).
::testing::AssertionResult SameBits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return ::testing::AssertionFailure() << "size/type differ";
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) {
      for (int x = 0; x < a.cols; ++x)
        if (std::memcmp(&a.at<float>(y, x), &b.at<float>(y, x), 4) != 0)
          return ::testing::AssertionFailure() << "first difference at (" << x << ", " << y
                                               << "): " << a.at<float>(y, x) << " vs " << b.at<float>(y, x);
    }
  return ::testing::AssertionSuccess();
}

// A random pair with piecewise disparities in [lo, lo + range) (integer, so occlusions and edges occur).
std::pair<cv::Mat, cv::Mat> RandomPair(int w, int h, int lo, int range, unsigned seed) {
  std::mt19937 gen(seed);
  cv::Mat tex = Texture(w, h, seed);
  cv::Mat disp(h, w, CV_32F);
  const int split = w / 3 + static_cast<int>(gen() % (w / 3));
  const float a = static_cast<float>(lo + gen() % range), b = static_cast<float>(lo + gen() % range);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) disp.at<float>(y, x) = x < split ? a : b;
  cv::Mat left = LeftFromRight(tex, disp);
  cv::Mat noise(h, w, CV_32F);
  cv::RNG(seed + 1).fill(noise, cv::RNG::NORMAL, 0, 3);
  return {To8U(left + noise), To8U(tex)};
}

// Every SIMD target of Matcher with options o gives exactly `expected` (which must have values to compare).
template <typename Matcher, typename Options>
void ExpectEveryTargetGives(Options o, const cv::Mat& left, const cv::Mat& right, const cv::Mat& expected,
                            const std::string& label) {
  for (const std::string& simd : StereoSimdTargets()) {
    o.simd = simd;
    SCOPED_TRACE(label + " simd " + simd);
    EXPECT_TRUE(SameBits(Matcher(o).Compute(left, right), expected));
  }
  EXPECT_GT(cv::countNonZero(expected == expected), left.cols * left.rows / 4);  // the comparison is not all-NaN
}

StereoSGMOptions SmallOptions() {
  StereoSGMOptions o;
  o.speckle_size = 0;
  o.fill = false;
  return o;
}

TEST(StereoSGM, MatchesScalarReferenceExactly) {
  struct Case {
    int w, h, min_d, num_d, paths, cw, ch, iw, grad;
    bool subpixel;
    double lr, uniq;
  };
  const std::vector<Case> cases = {
      {41, 23, 0, 16, 8, 9, 7, 0, 10, true, 1.0, 0.05}, {37, 19, -3, 13, 4, 5, 5, 0, 0, true, 1.0, 0.05},
      {50, 20, 2, 21, 5, 9, 7, 16, 0, true, 0.0, 0.1},  {33, 17, -20, 9, 8, 3, 3, 8, 20, false, -1.0, 0.0},
      {29, 15, 5, 40, 8, 7, 5, 0, 5, true, 2.0, 0.02},  // more disparities than a band of pixels can use
  };
  unsigned seed = 1;
  for (const Case& c : cases) {
    const auto [left, right] = RandomPair(c.w, c.h, std::max(0, c.min_d), std::max(1, std::min(c.num_d, 8)), seed++);
    StereoSGMOptions o = SmallOptions();
    o.min_disparity = c.min_d;
    o.num_disparities = c.num_d;
    o.paths = c.paths;
    o.census_width = c.cw;
    o.census_height = c.ch;
    o.intensity_weight = c.iw;
    o.p2_gradient = c.grad;
    o.subpixel = c.subpixel;
    o.lr_check = c.lr;
    o.uniqueness = c.uniq;
    ExpectEveryTargetGives<StereoSGM>(o, left, right, reference::ReferenceSGM(left, right, o),
                                      "case " + std::to_string(seed - 1));
  }
}

TEST(StereoSGM, IdenticalForEveryThreadCountAndSimdLevel) {
  const auto [left, right] = RandomPair(230, 140, 3, 30, 42);
  StereoSGMOptions o;
  o.min_disparity = -4;
  o.num_disparities = 50;
  for (int paths : {4, 5, 8}) {
    o.paths = paths;
    o.num_threads = 1;
    o.simd = "auto";
    const StereoResult ref = StereoSGM(o).Compute(left, right, kStereoConfidence | kStereoFixed16);
    for (const std::string& simd : StereoSimdTargets())
      for (int threads : test_support::FullOrSanitized({1, 2, 3}, {3})) {
        o.simd = simd;
        o.num_threads = threads;
        SCOPED_TRACE(std::to_string(paths) + " paths, " + simd + ", " + std::to_string(threads) + " threads");
        const StereoResult r = StereoSGM(o).Compute(left, right, kStereoConfidence | kStereoFixed16);
        EXPECT_TRUE(SameBits(r.disparity, ref.disparity));
        EXPECT_TRUE(SameBits(r.confidence, ref.confidence));
        EXPECT_EQ(cv::norm(r.fixed16, ref.fixed16, cv::NORM_INF), 0);
      }
  }
}

TEST(StereoSGM, StripsAreDeterministicAndCloseToOneStrip) {
  const auto [left, right] = RandomPair(200, 150, 2, 20, 11);
  StereoSGMOptions o;
  o.num_disparities = 32;
  const cv::Mat whole = StereoSGM(o).Compute(left, right);
  o.strip_rows = 20;  // 8 strips, each warmed up 48 rows beyond its edges
  o.num_threads = 1;
  const cv::Mat strips = StereoSGM(o).Compute(left, right);
  for (const std::string& simd : StereoSimdTargets())
    for (int threads : {2, 3}) {
      o.simd = simd;
      o.num_threads = threads;
      EXPECT_TRUE(SameBits(StereoSGM(o).Compute(left, right), strips)) << simd << " " << threads;
    }
  int close = 0;
  for (int y = 0; y < whole.rows; ++y)
    for (int x = 0; x < whole.cols; ++x) close += std::abs(whole.at<float>(y, x) - strips.at<float>(y, x)) <= 0.5f;
  EXPECT_GT(close, 0.98 * whole.total());
}

TEST(StereoBlockMatcher, MatchesScalarReferenceExactly) {
  struct Case {
    int w, h, min_d, num_d, block, threads;
    bool subpixel;
    double lr, uniq;
  };
  const std::vector<Case> cases = {
      {41, 23, 0, 16, 9, 1, true, 1.0, 0.05},   {37, 19, -3, 13, 5, 2, true, 1.0, 0.05},
      {50, 20, 2, 21, 3, 3, true, 0.0, 0.1},    {33, 17, -20, 9, 15, 1, false, -1.0, 0.0},
      {29, 15, 5, 40, 7, 2, true, 2.0, 0.02},    // more disparities than a band of pixels can use
      {70, 40, -36, 82, 9, 2, true, 1.0, 0.05},  // the speckle decoder's range: negative and positive
  };
  unsigned seed = 11;
  for (const Case& c : cases) {
    const auto [left, right] = RandomPair(c.w, c.h, std::max(0, c.min_d), std::max(1, std::min(c.num_d, 8)), seed++);
    StereoBlockOptions o;
    o.speckle_size = 0;
    o.fill = false;
    o.min_disparity = c.min_d;
    o.num_disparities = c.num_d;
    o.block_size = c.block;
    o.num_threads = c.threads;
    o.subpixel = c.subpixel;
    o.lr_check = c.lr;
    o.uniqueness = c.uniq;
    ExpectEveryTargetGives<StereoBlockMatcher>(o, left, right, reference::ReferenceBlock(left, right, o),
                                               "case " + std::to_string(seed - 11));
  }
}

TEST(StereoBlockMatcher, IdenticalForEveryThreadCountAndSimdLevel) {
  const auto [left, right] = RandomPair(160, 90, 0, 20, 7);
  StereoBlockOptions o;
  o.num_disparities = 24;
  o.num_threads = 1;
  const cv::Mat ref = StereoBlockMatcher(o).Compute(left, right);
  for (const std::string& simd : StereoSimdTargets())
    for (int threads : {2, 3}) {
      o.simd = simd;
      o.num_threads = threads;
      EXPECT_TRUE(SameBits(StereoBlockMatcher(o).Compute(left, right), ref)) << simd << " " << threads;
    }
}

double RmsInterior(const cv::Mat& d, const cv::Mat& truth, int margin_left, int margin, double* valid_share) {
  double sum = 0;
  long n = 0, all = 0;
  for (int y = margin; y < d.rows - margin; ++y)
    for (int x = margin_left; x < d.cols - margin; ++x) {
      ++all;
      const float v = d.at<float>(y, x);
      if (!std::isfinite(v)) continue;
      const double e = v - truth.at<float>(y, x);
      sum += e * e;
      ++n;
    }
  *valid_share = double(n) / all;
  return std::sqrt(sum / std::max(1L, n));
}

TEST(StereoSGM, RecoversConstantAndSlantedDisparitySubpixel) {
  const int w = 320, h = 200;
  const cv::Mat tex = Texture(w, h, 5);
  cv::Mat constant(h, w, CV_32F, cv::Scalar(17.3f)), slanted(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) slanted.at<float>(y, x) = 8.0f + 0.03f * x + 0.02f * y;
  for (const cv::Mat* truth : {&constant, &slanted}) {
    const cv::Mat left = To8U(LeftFromRight(tex, *truth)), right = To8U(tex);
    StereoSGMOptions o;
    o.num_disparities = 32;
    double valid;
    const double rms = RmsInterior(StereoSGM(o).Compute(left, right), *truth, 32, 8, &valid);
    EXPECT_LT(rms, 0.1) << (truth == &constant ? "constant" : "slanted");
    EXPECT_GT(valid, 0.99);
    o.subpixel = false;
    const double rms_int = RmsInterior(StereoSGM(o).Compute(left, right), *truth, 32, 8, &valid);
    EXPECT_GT(rms_int, rms);  // sub-pixel refinement is what gets it there
  }
}

struct PairScores {
  eval::Scores ours, ours_nofill, opencv;
};

PairScores ScorePair(const eval::Pair& p) {
  cv::Mat gl, gr;
  cv::cvtColor(p.left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(p.right, gr, cv::COLOR_BGR2GRAY);
  PairScores s;
  StereoSGMOptions o;
  o.num_disparities = p.num_disparities;
  s.ours = eval::Score(StereoSGM(o).Compute(gl, gr), p.gt);
  o.fill = false;
  s.ours_nofill = eval::Score(StereoSGM(o).Compute(gl, gr), p.gt);
  // OpenCV's StereoSGBM, 3-way mode, the usual settings for grey input with block size 3.
  auto sgbm =
      cv::StereoSGBM::create(0, p.num_disparities, 3, 72, 288, 1, 63, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat f;
  sgbm->compute(gl, gr, f);
  cv::Mat d(f.size(), CV_32F);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) d.at<float>(y, x) = f.at<int16_t>(y, x) < 0 ? NAN : f.at<int16_t>(y, x) / 16.f;
  s.opencv = eval::Score(d, p.gt);
  return s;
}

const std::string kStereoData = STEREORIG_STEREO_DATA;

TEST(StereoSGM, MiddleburyAccuracyBeatsOpenCV) {
  for (const std::string name : {"teddy", "cones"}) {
    const eval::Pair p = eval::LoadMiddlebury2003(kStereoData, name);
    ASSERT_FALSE(p.left.empty() || p.gt.empty()) << "missing " << kStereoData << "/" << name;
    const PairScores s = ScorePair(p);
    SCOPED_TRACE(name);
    // With filling: at most half of OpenCV's bad-2.0 (measured: teddy 7.3% vs 22.8%, cones 8.9% vs 22.0%).
    EXPECT_LT(s.ours.bad2, 0.5 * s.opencv.bad2);
    EXPECT_LT(s.ours.bad2, 0.095);
    EXPECT_GE(s.ours.density, 0.97);
    // Without filling: fewer errors among our valid pixels than OpenCV among its own (3.6% / 3.4% measured vs
    // 4.8% / 4.1%), at a higher density (85% / 87% measured, OpenCV 81%).
    EXPECT_LT(s.ours_nofill.bad2_valid, s.opencv.bad2_valid);
    EXPECT_GT(s.ours_nofill.density, s.opencv.density);
    EXPECT_GT(s.ours_nofill.density, 0.83);
  }
}

TEST(StereoSGM, AloeHalfSizeAccuracy) {
  const eval::Pair p = eval::LoadAloeHalf(STEREORIG_OPENCV_DATA);
  ASSERT_FALSE(p.left.empty()) << "opencv-doc's Aloe pair is missing";
  const PairScores s = ScorePair(p);
  EXPECT_LT(s.ours.bad2, 0.5 * s.opencv.bad2);  // measured 7% vs 32%
  EXPECT_LT(s.ours.bad2, 0.10);
  EXPECT_GE(s.ours.density, 0.97);
  EXPECT_LT(s.ours_nofill.bad2_valid, 0.04);
}

TEST(StereoBlockMatcher, TeddyAccuracy) {
  const eval::Pair p = eval::LoadMiddlebury2003(kStereoData, "teddy");
  ASSERT_FALSE(p.left.empty());
  StereoBlockOptions o;
  const eval::Scores s = eval::Score(StereoBlockMatcher(o).Compute(p.left, p.right), p.gt);
  EXPECT_LT(s.bad2, 0.20);  // measured 15.5%: worse than SGM, better than OpenCV's StereoBM (35.6%)
  EXPECT_GE(s.density, 0.97);
}

TEST(StereoSGM, ColourAndSixteenBitInputs) {
  const auto [left, right] = RandomPair(120, 80, 2, 10, 3);
  StereoSGMOptions o;
  o.num_disparities = 16;
  const cv::Mat grey = StereoSGM(o).Compute(left, right);
  cv::Mat l3, r3, l16, r16;
  cv::cvtColor(left, l3, cv::COLOR_GRAY2RGB);
  cv::cvtColor(right, r3, cv::COLOR_GRAY2RGB);
  EXPECT_TRUE(SameBits(StereoSGM(o).Compute(l3, r3), grey));  // equal channels: same grey
  left.convertTo(l16, CV_16U, 256);
  right.convertTo(r16, CV_16U, 256);
  EXPECT_TRUE(SameBits(StereoSGM(o).Compute(l16, r16), grey));  // census is scale-free, P2 scale brought to 8 bit
}

TEST(StereoSGM, OptionalOutputs) {
  const auto [left, right] = RandomPair(100, 60, 1, 10, 9);
  StereoSGMOptions o;
  o.num_disparities = 20;
  o.min_disparity = -2;
  o.fill = false;
  const StereoResult r = StereoSGM(o).Compute(left, right, kStereoConfidence | kStereoFixed16);
  ASSERT_EQ(r.confidence.type(), CV_32FC1);
  ASSERT_EQ(r.fixed16.type(), CV_16SC1);
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) {
      const float d = r.disparity.at<float>(y, x), c = r.confidence.at<float>(y, x);
      if (std::isnan(d)) {
        EXPECT_EQ(r.fixed16.at<int16_t>(y, x), 16 * (o.min_disparity - 1));
        EXPECT_EQ(c, 0.f);
      } else {
        EXPECT_EQ(r.fixed16.at<int16_t>(y, x), std::lround(16.0 * d));
        EXPECT_GE(c, 0.f);
        EXPECT_LE(c, 1.f);
      }
    }
  EXPECT_TRUE(StereoSGM(o).Compute(left, right, 0).confidence.empty());
}

template <typename F>
void ExpectInvalid(F&& f, const std::string& argument) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << argument;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(argument + ":", 0), 0u) << e.what();
  }
}

TEST(StereoSGM, BadArgumentsThrowNamingThem) {
  auto with = [](auto set) {
    StereoSGMOptions o;
    set(o);
    return [o] { StereoSGM m(o); };
  };
  ExpectInvalid(with([](auto& o) { o.num_disparities = 0; }), "num_disparities");
  ExpectInvalid(with([](auto& o) { o.paths = 3; }), "paths");
  ExpectInvalid(with([](auto& o) { o.census_width = 4; }), "census");
  ExpectInvalid(with([](auto& o) { o.census_width = 11, o.census_height = 7; }), "census");
  ExpectInvalid(with([](auto& o) { o.p2 = 5; }), "p2");
  ExpectInvalid(with([](auto& o) { o.p1 = -1; }), "p1");
  ExpectInvalid(with([](auto& o) { o.uniqueness = 1.5; }), "uniqueness");
  ExpectInvalid(with([](auto& o) { o.speckle_size = -1; }), "speckle_size");
  ExpectInvalid(with([](auto& o) { o.speckle_range = -1; }), "speckle_range");
  ExpectInvalid(with([](auto& o) { o.num_threads = -2; }), "num_threads");
  ExpectInvalid(with([](auto& o) { o.strip_rows = -1; }), "strip_rows");
  ExpectInvalid(with([](auto& o) { o.simd = "avx9"; }), "simd");
  ExpectInvalid(with([](auto& o) { o.intensity_weight = 64, o.intensity_truncation = 255; }), "intensity_weight");
  const StereoSGM m;
  const cv::Mat a(40, 60, CV_8U, cv::Scalar(3));
  ExpectInvalid([&] { m.Compute(cv::Mat(), a); }, "left");
  ExpectInvalid([&] { m.Compute(a, cv::Mat(40, 61, CV_8U)); }, "right");
  ExpectInvalid([&] { m.Compute(a, cv::Mat(40, 60, CV_16U)); }, "right");
  ExpectInvalid([&] { m.Compute(cv::Mat(40, 60, CV_32F), cv::Mat(40, 60, CV_32F)); }, "left");
  ExpectInvalid([&] { m.Compute(cv::Mat(4, 60, CV_8U), cv::Mat(4, 60, CV_8U)); }, "census");
  StereoSGMOptions far;
  far.min_disparity = 100;
  ExpectInvalid([&] { StereoSGM(far).Compute(a, a); }, "min_disparity");
  StereoBlockOptions b;
  b.block_size = 4;
  ExpectInvalid([&] { StereoBlockMatcher m2(b); }, "block_size");
}

}  // namespace
}  // namespace stereorig
