#include "stereorig/image/image_io.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "stereorig/core/atomic_file.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

// Why a JPEG or PNG file is incomplete, or "" when it ends as its format says a file ends. OpenCV decodes a cut
// file anyway (libjpeg fills the rest with grey, libpng stops with a warning), which a calibration would use as
// if whole.
std::string TruncationOf(const std::vector<uchar>& b) {
  const auto ends_with_within = [&](const char* tail, std::size_t n, std::size_t slack) {
    if (b.size() < n) return false;
    const std::size_t first = b.size() > n + slack ? b.size() - n - slack : 0;
    for (std::size_t i = b.size() - n + 1; i-- > first;)
      if (std::memcmp(b.data() + i, tail, n) == 0) return true;
    return false;
  };
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
    // End of image marker; some cameras pad the file after it.
    if (!ends_with_within("\xFF\xD9", 2, 4096)) return "the JPEG file is cut short (no end-of-image marker)";
  } else if (b.size() >= 8 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0) {
    if (!ends_with_within("IEND", 4, 64)) return "the PNG file is cut short (no IEND chunk)";
  }
  return "";
}

}  // namespace

cv::Mat ImRead(const std::string& path, ImreadMode mode) {
  Require(path.find('\0') == std::string::npos, "path", "a path without NUL bytes");
  // The file's kind first: opening a FIFO blocks until a writer comes, a device may never end.
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw DeviceError(path + ": cannot open image file (missing or unreadable)");
  if (std::filesystem::is_directory(status)) throw DeviceError(path + ": is a directory, expected an image file");
  if (!std::filesystem::is_regular_file(status))
    throw DeviceError(path + ": not a regular file (a FIFO, device or socket), expected an image file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DeviceError(path + ": cannot open image file (missing or unreadable)");
  const std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw DeviceError(path + ": read error");
  const std::string cut = TruncationOf(bytes);
  if (!cut.empty()) throw FormatError(path + ": " + cut);
  int flags = cv::IMREAD_UNCHANGED;
  if (mode == ImreadMode::kGray) flags = cv::IMREAD_GRAYSCALE;
  if (mode == ImreadMode::kColor) flags = cv::IMREAD_COLOR;
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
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
  // OpenCV's JPEG, WebP and BMP encoders take 16-bit images too, but store them cut to 8 bits.
  const bool sixteen_bit_format =
      ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".pgm" || ext == ".ppm" || ext == ".pnm";
  Require(image.depth() == CV_8U || image.depth() == CV_16U || (image.depth() == CV_32F && float_format), "image",
          "expected uint8 or uint16 (float32 only for .pfm, .tif, .tiff, .exr files)");
  Require(
      image.depth() != CV_16U || sixteen_bit_format, "image",
      "uint16 images need a 16-bit format (.png, .tif, .tiff, .pgm, .ppm, .pnm); '" + ext + "' would keep only 8 bits");
  cv::Mat bgr = image;
  if (image.channels() == 3) cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_RGBA2BGRA);
  // Encoded in memory, then written in full or not at all (AtomicFile): OpenCV's own file writers report
  // neither a full disk nor a short write.
  try {
    if (ext == ".exr") {
      // The EXR encoder writes only to a file name: it writes the temporary, which Commit() syncs and renames.
      AtomicFile file(path);
      if (!cv::imwrite(file.temp_path(), bgr) || std::filesystem::file_size(file.temp_path()) == 0)
        throw FormatError(path + ": OpenCV's EXR encoder wrote nothing");
      file.Commit();
      return;
    }
    std::vector<uchar> bytes;
    if (!cv::imencode(ext, bgr, bytes))
      throw FormatError(path + ": cannot encode the image as '" + ext + "' (unknown or unsupported extension)");
    WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  } catch (const cv::Exception& e) {
    throw FormatError(path + ": cannot write this image in this format (" + e.what() + ")");
  }
}

}  // namespace stereorig
