#include "stereorig/image/image_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereorig/core/error.h"

namespace stereorig {

cv::Mat ImRead(const std::string& path, ImreadMode mode) {
  if (!std::ifstream(path).good()) throw DeviceError(path + ": cannot open image file (missing or unreadable)");
  if (std::filesystem::is_directory(path)) throw DeviceError(path + ": is a directory, expected an image file");
  int flags = cv::IMREAD_UNCHANGED;
  if (mode == ImreadMode::kGray) flags = cv::IMREAD_GRAYSCALE;
  if (mode == ImreadMode::kColor) flags = cv::IMREAD_COLOR;
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw FormatError(path + ": not a readable image (" + e.what() + ")");
  }
  if (image.empty()) throw FormatError(path + ": not a readable image");
  if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2RGBA);
  return image;
}

void ImWrite(const std::string& path, const cv::Mat& image) {
  Require(!image.empty(), "image", "must not be empty");
  Require(image.channels() == 1 || image.channels() == 3 || image.channels() == 4, "image",
          "expected 1, 3 or 4 channels");
  const std::size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool float_format = ext == ".pfm" || ext == ".tif" || ext == ".tiff" || ext == ".exr";
  Require(image.depth() == CV_8U || image.depth() == CV_16U || (image.depth() == CV_32F && float_format), "image",
          "expected uint8 or uint16 (float32 only for .pfm, .tif, .tiff, .exr files)");
  cv::Mat bgr = image;
  if (image.channels() == 3) cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_RGBA2BGRA);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw FormatError(path + ": cannot write this image in this format (" + e.what() + ")");
  }
  if (!ok) throw DeviceError(path + ": cannot write image (unknown extension or unwritable folder)");
}

}  // namespace stereorig
