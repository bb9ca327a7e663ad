#include "stereorig/image/color.h"

#include <algorithm>
#include <cctype>

#include <opencv2/imgproc.hpp>

#include "stereorig/core/error.h"

namespace stereorig {
namespace {

std::string Describe(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " with " + std::to_string(m.channels()) + " channels";
}

cv::Mat ToGray(const cv::Mat& image, bool bgr) {
  Require(!image.empty(), "image", "a non-empty image");
  const int depth = image.depth();
  Require(depth == CV_8U || depth == CV_16U || depth == CV_32F, "image", "8-bit, 16-bit or float32 pixels");
  switch (image.channels()) {
    case 1: return image;
    case 3: {
      cv::Mat gray;
      cv::cvtColor(image, gray, bgr ? cv::COLOR_BGR2GRAY : cv::COLOR_RGB2GRAY);
      return gray;
    }
    case 4: {
      cv::Mat gray;
      cv::cvtColor(image, gray, bgr ? cv::COLOR_BGRA2GRAY : cv::COLOR_RGBA2GRAY);
      return gray;
    }
    default: throw InvalidArgument("image: expected 1, 3 or 4 channels, got " + Describe(image));
  }
}

}  // namespace

BayerPattern ParseBayerPattern(const std::string& name, const char* argument) {
  std::string p = name.rfind("bayer_", 0) == 0 ? name.substr(6) : name;
  std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (p == "rggb") return BayerPattern::kRGGB;
  if (p == "bggr") return BayerPattern::kBGGR;
  if (p == "grbg") return BayerPattern::kGRBG;
  if (p == "gbrg") return BayerPattern::kGBRG;
  throw InvalidArgument(std::string(argument) +
                        ": expected 'rggb', 'bggr', 'grbg' or 'gbrg' (the top-left 2x2 block, row by row), got '" +
                        name + "'");
}

cv::Mat Demosaic(const cv::Mat& mosaic, BayerPattern pattern) {
  Require(mosaic.channels() == 1 && (mosaic.depth() == CV_8U || mosaic.depth() == CV_16U), "raw",
          "a one-channel 8- or 16-bit Bayer mosaic, got " + Describe(mosaic));
  Require(mosaic.rows >= 2 && mosaic.cols >= 2, "raw", "a mosaic of at least 2x2 pixels, got " + Describe(mosaic));
  // OpenCV names a conversion by the pixels at (1, 1) and (1, 2), the "opposite" block of ours.
  int code = cv::COLOR_BayerBG2RGB;
  switch (pattern) {
    case BayerPattern::kRGGB: code = cv::COLOR_BayerBG2RGB; break;
    case BayerPattern::kBGGR: code = cv::COLOR_BayerRG2RGB; break;
    case BayerPattern::kGRBG: code = cv::COLOR_BayerGB2RGB; break;
    case BayerPattern::kGBRG: code = cv::COLOR_BayerGR2RGB; break;
  }
  cv::Mat rgb;
  cv::cvtColor(mosaic, rgb, code);
  return rgb;
}

cv::Mat RgbToGray(const cv::Mat& image) { return ToGray(image, false); }

cv::Mat BgrToGray(const cv::Mat& image) { return ToGray(image, true); }

cv::Mat RgbToHsv(const cv::Mat& rgb) {
  Require(rgb.channels() == 3, "rgb", "an (H, W, 3) RGB image, got " + Describe(rgb));
  const int depth = rgb.depth();
  Require(depth == CV_8U || depth == CV_16U || depth == CV_32F, "rgb", "8-bit, 16-bit or float32 pixels");
  cv::Mat unit, hsv;
  rgb.convertTo(unit, CV_32F, depth == CV_8U ? 1.0 / 255 : depth == CV_16U ? 1.0 / 65535 : 1.0);
  cv::cvtColor(unit, hsv, cv::COLOR_RGB2HSV);  // float: H in degrees, S and V in [0, 1]
  // H can round to exactly 360 for hues just below red; the convention is [0, 360).
  for (int r = 0; r < hsv.rows; ++r) {
    cv::Vec3f* p = hsv.ptr<cv::Vec3f>(r);
    for (int x = 0; x < hsv.cols; ++x)
      if (p[x][0] >= 360.f) p[x][0] -= 360.f;
  }
  return hsv;
}

}  // namespace stereorig
