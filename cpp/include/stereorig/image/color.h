#pragma once
// Color conversions of camera images: one arithmetic for the whole library, OpenCV's cvtColor (the tests compare
// with it), so that the matchers, the detectors, the devices, the ROS nodes and the Python API agree to the bit.
#include <string>

#include <opencv2/core.hpp>

namespace stereorig {

// A Bayer mosaic's top-left 2x2 block, row by row, as V4L2 names it: kRGGB is R G / G B.
enum class BayerPattern { kRGGB, kBGGR, kGRBG, kGBRG };

// "rggb", "bggr", "grbg", "gbrg" (any case, with or without "bayer_"); InvalidArgument naming `argument` otherwise.
BayerPattern ParseBayerPattern(const std::string& name, const char* argument = "pattern");

// (H, W) 8- or 16-bit mosaic -> (H, W, 3) RGB of the same depth, OpenCV's bilinear demosaicing.
cv::Mat Demosaic(const cv::Mat& mosaic, BayerPattern pattern);

// Luma 0.299 R + 0.587 G + 0.114 B (BT.601) of an RGB or RGBA image (8U, 16U or 32F), the same depth; a
// one-channel image is returned as it is (shared, not copied).
cv::Mat RgbToGray(const cv::Mat& image);
// The same for OpenCV's BGR / BGRA channel order (images decoded by imread / imdecode).
cv::Mat BgrToGray(const cv::Mat& image);

// (H, W, 3) RGB -> float32 HSV: H in degrees [0, 360) (0 where S = 0), S and V in [0, 1]. 8-bit input is scaled
// by 1/255, 16-bit by 1/65535; float input must already be in [0, 1].
cv::Mat RgbToHsv(const cv::Mat& rgb);

}  // namespace stereorig
