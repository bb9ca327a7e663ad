// Speckle decoding: our row matchers against the reference image, then 1/Z = 1/Z0 + d/(f b).
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "depth/structured_light/local_contrast.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/structured_light.h"

namespace stereorig {
namespace {

void CheckGeometry(const StructuredLightGeometry& g) {
  Require(std::isfinite(g.focal) && g.focal > 0.0, "f", "expected a positive focal length in pixels");
  Require(std::isfinite(g.baseline) && g.baseline != 0.0, "b", "expected a finite non-zero baseline in metres");
  Require(std::isfinite(g.z0) && g.z0 > 0.0, "z0", "expected a positive reference distance in metres");
}

void CheckRange(double z_min, double z_max) {
  Require(std::isfinite(z_min) && z_min > 0.0, "z_min", "expected a positive nearest depth in metres");
  Require(!std::isnan(z_max) && z_max > z_min, "z_max", "expected a farthest depth greater than z_min");
}

}  // namespace

double SpeckleDisparityFromDepth(const StructuredLightGeometry& g, double z) {
  return g.focal * g.baseline * (1.0 / z - 1.0 / g.z0);
}

double SpeckleDepthFromDisparity(const StructuredLightGeometry& g, double d) {
  const double inv = 1.0 / g.z0 + d / (g.focal * g.baseline);
  return inv > 0.0 && std::isfinite(inv) ? 1.0 / inv : std::numeric_limits<double>::quiet_NaN();
}

void SpeckleDisparityRange(const StructuredLightGeometry& g, double z_min, double z_max, int* min_disparity,
                           int* num_disparities) {
  CheckGeometry(g);
  CheckRange(z_min, z_max);
  const double a = SpeckleDisparityFromDepth(g, z_min), b = SpeckleDisparityFromDepth(g, z_max);
  const double lo = std::floor(std::min(a, b)) - 1.0, hi = std::ceil(std::max(a, b)) + 1.0;
  Require(hi - lo < 4096.0, "z_min", "the depth range spans more than 4096 pixels of disparity");
  *min_disparity = static_cast<int>(lo);
  *num_disparities = static_cast<int>(hi - lo) + 1;
}

namespace {
// Depth of one row of disparities (d and z may be the same row): 1/Z = 1/Z0 + d/(f b), NaN outside
// [z_min, z_max] or where d is NaN.
void DepthRow(const float* d, float* z, int n, const StructuredLightGeometry& g, double z_min, double z_max) {
  const double inv_z0 = 1.0 / g.z0, inv_fb = 1.0 / (g.focal * g.baseline);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int x = 0; x < n; ++x) {
    const double inv = inv_z0 + d[x] * inv_fb;  // NaN stays NaN
    const double zz = 1.0 / inv;
    z[x] = inv > 0.0 && zz >= z_min && zz <= z_max ? static_cast<float>(zz) : nan;
  }
}
}  // namespace

cv::Mat SpeckleDepthFromDisparity(const cv::Mat& disparity, const StructuredLightGeometry& g, double z_min,
                                  double z_max) {
  CheckGeometry(g);
  CheckRange(z_min, z_max);
  Require(disparity.type() == CV_32FC1, "disparity", "expected a CV_32FC1 disparity image");
  cv::Mat depth(disparity.size(), CV_32FC1);
  for (int y = 0; y < disparity.rows; ++y)
    DepthRow(disparity.ptr<float>(y), depth.ptr<float>(y), disparity.cols, g, z_min, z_max);
  return depth;
}

namespace {
// The post-processing both decoders share: holes stay holes (NaN = the pattern is not matched there).
template <typename Options>
Options SpecklePostprocessing(Options o) {
  o.uniqueness = 0.05;
  o.lr_check = 1.0;
  o.speckle_size = 60;
  o.speckle_range = 1.0;
  o.fill = false;
  return o;
}
}  // namespace

StereoBlockOptions SpeckleDecodeOptions::DefaultBlock() {
  StereoBlockOptions o;
  o.block_size = 9;
  return SpecklePostprocessing(o);
}

StereoSGMOptions SpeckleDecodeOptions::DefaultSGM() {
  StereoSGMOptions o;
  o.paths = 4;
  o.census_width = 9;
  o.census_height = 7;
  return SpecklePostprocessing(o);
}

SpeckleDecoder::SpeckleDecoder(const StructuredLightGeometry& geometry, const SpeckleDecodeOptions& options)
    : geometry_(geometry), options_(options), reference_cache_(std::make_shared<ReferenceCache>()) {
  CheckGeometry(geometry);
  Require(options.normalize_window == 0 ||
              (options.normalize_window >= 3 && options.normalize_window <= speckle_detail::kMaxContrastWindow &&
               options.normalize_window % 2 == 1),
          "normalize_window",
          "expected 0 (off) or an odd window of 3.." + std::to_string(speckle_detail::kMaxContrastWindow) +
              " pixels, got " + std::to_string(options.normalize_window));
  Require(std::isfinite(options.normalize_eps) && options.normalize_eps > 0.0, "normalize_eps",
          "expected a positive intensity (8-bit DN)");
  SpeckleDisparityRange(geometry, options.z_min, options.z_max, &min_disparity_, &num_disparities_);
  if (options.method == SpeckleMatcher::kBlock) {
    StereoBlockOptions o = options.block;
    o.min_disparity = min_disparity_;
    o.num_disparities = num_disparities_;
    o.fill = false;
    block_ = std::make_shared<StereoBlockMatcher>(o);
  } else {
    StereoSGMOptions o = options.sgm;
    o.min_disparity = min_disparity_;
    o.num_disparities = num_disparities_;
    o.fill = false;
    sgm_ = std::make_shared<StereoSGM>(o);
  }
}

cv::Mat SpeckleDecoder::Decode(const cv::Mat& ir, const cv::Mat& reference, cv::Mat* disparity) const {
  Require(!ir.empty() && (ir.type() == CV_8UC1 || ir.type() == CV_16UC1), "ir",
          "expected a single-channel uint8 or uint16 IR image");
  Require(reference.type() == ir.type() && reference.size() == ir.size(), "reference",
          "expected an image of the IR image's size and type");
  cv::Mat a = ir, b = reference;
  if (options_.normalize_window > 0) {
    const double eps = options_.normalize_eps * (ir.depth() == CV_16U ? 256.0 : 1.0);
    a = speckle_detail::NormalizeContrast(ir, options_.normalize_window, eps, MatcherThreads());
    b = NormalizedReference(reference, eps);
  }
  cv::Mat d = block_ ? block_->Compute(a, b) : sgm_->Compute(a, b);
  if (disparity) return SpeckleDepthFromDisparity(*disparity = d, geometry_, options_.z_min, options_.z_max);
  // Nobody else holds the matcher's fresh disparity image: it becomes the depth image in place.
  for (int y = 0; y < d.rows; ++y)
    DepthRow(d.ptr<float>(y), d.ptr<float>(y), d.cols, geometry_, options_.z_min, options_.z_max);
  return d;
}

// The reference is the same image frame after frame: normalized once, reused while its pixels are unchanged
// (compared in full, ~20 us for VGA, so an edited or different reference is never mistaken for the cached one).
struct SpeckleDecoder::ReferenceCache {
  std::mutex mutex;
  cv::Mat raw, normalized;
};

cv::Mat SpeckleDecoder::NormalizedReference(const cv::Mat& reference, double eps) const {
  ReferenceCache& c = *reference_cache_;
  std::lock_guard<std::mutex> lock(c.mutex);
  const bool same = !c.raw.empty() && c.raw.size() == reference.size() && c.raw.type() == reference.type() &&
                    cv::norm(c.raw, reference, cv::NORM_INF) == 0;
  if (!same) {
    c.raw = reference.clone();
    c.normalized = speckle_detail::NormalizeContrast(reference, options_.normalize_window, eps, MatcherThreads());
  }
  return c.normalized;
}

int SpeckleDecoder::MatcherThreads() const {
  return options_.method == SpeckleMatcher::kBlock ? options_.block.num_threads : options_.sgm.num_threads;
}

cv::Mat DecodeSpeckle(const cv::Mat& ir, const cv::Mat& reference, const StructuredLightGeometry& geometry,
                      const SpeckleDecodeOptions& options, cv::Mat* disparity) {
  return SpeckleDecoder(geometry, options).Decode(ir, reference, disparity);
}

}  // namespace stereorig
