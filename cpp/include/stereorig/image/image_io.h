#pragma once
// Image files through OpenCV's codecs, with stereorig's conventions: colour is RGB (not BGR), 16-bit
// PNG/PGM keep their depth, and failures throw (FormatError for unreadable content, DeviceError for I/O).
#include <opencv2/core.hpp>
#include <string>

namespace stereorig {

enum class ImreadMode { kUnchanged, kGray, kColor };

// RGB(A) or grey as stored (kUnchanged), forced grey, or forced 3-channel RGB.
cv::Mat ImRead(const std::string& path, ImreadMode mode = ImreadMode::kUnchanged);
// Writes an RGB / RGBA / grey image, 8 or 16 bit (float32 for .pfm/.tif/.exr); the format follows the extension.
void ImWrite(const std::string& path, const cv::Mat& image);

}  // namespace stereorig
