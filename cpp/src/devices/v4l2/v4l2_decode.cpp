#include "devices/v4l2/v4l2_decode.h"

#include "devices/yuv422_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/frames.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::v4l2 {
namespace {

// Y'CbCr -> R'G'B' in 16.16 fixed point: R = y * (Y - y0) + rv * (Cr - 128), and so on.
struct YuvCoefficients {
  int y_offset, y_scale, rv, gu, gv, bu;
};

YuvCoefficients Coefficients(const YuvSpec& spec) {
  const double kr = spec.bt709 ? 0.2126 : 0.299, kb = spec.bt709 ? 0.0722 : 0.114, kg = 1.0 - kr - kb;
  const double y_scale = spec.full_range ? 1.0 : 255.0 / 219.0;
  const double c_scale = spec.full_range ? 1.0 : 255.0 / 224.0;
  auto fixed = [](double v) { return static_cast<int>(std::lround(v * 65536.0)); };
  return {spec.full_range ? 0 : 16,
          fixed(y_scale),
          fixed(c_scale * 2.0 * (1.0 - kr)),
          fixed(c_scale * 2.0 * kb * (1.0 - kb) / kg),
          fixed(c_scale * 2.0 * kr * (1.0 - kr) / kg),
          fixed(c_scale * 2.0 * (1.0 - kb))};
}

// OpenCV names a Bayer conversion by the second row's second and third pixels, so the pattern of the top-left
// block maps to the "opposite" code (checked against our own mosaics in test_v4l2_decode.cpp).
int BayerCode(PixelFormat pattern) {
  switch (pattern) {
    case PixelFormat::kBayerRggb: return cv::COLOR_BayerBG2RGB;
    case PixelFormat::kBayerBggr: return cv::COLOR_BayerRG2RGB;
    case PixelFormat::kBayerGrbg: return cv::COLOR_BayerGB2RGB;
    case PixelFormat::kBayerGbrg: return cv::COLOR_BayerGR2RGB;
    default: break;
  }
  throw InvalidArgument("pattern: expected bayer_rggb, bayer_bggr, bayer_grbg or bayer_gbrg, got " +
                        std::string(PixelFormatName(pattern)));
}

int BytesPerNativePixel(NativeFormat f) {
  switch (f) {
    case NativeFormat::kYuyv:
    case NativeFormat::kUyvy:
    case NativeFormat::kY16: return 2;
    case NativeFormat::kRgb24:
    case NativeFormat::kBgr24: return 3;
    case NativeFormat::kMjpeg: return 0;
    default: return 1;
  }
}

void CopyRows(const RawImage& raw, std::size_t row_bytes, std::uint8_t* dst) {
  for (int r = 0; r < raw.height; ++r)
    std::memcpy(dst + static_cast<std::size_t>(r) * row_bytes, raw.data + static_cast<std::size_t>(r) * raw.stride,
                row_bytes);
}

}  // namespace

PixelFormat ModeFormat(NativeFormat format) {
  switch (format) {
    case NativeFormat::kYuyv: return PixelFormat::kYuyv;
    case NativeFormat::kUyvy: return PixelFormat::kYuv422;
    case NativeFormat::kGrey: return PixelFormat::kGray8;
    case NativeFormat::kY16: return PixelFormat::kGray16;
    case NativeFormat::kRgb24:
    case NativeFormat::kBgr24: return PixelFormat::kRgb888;
    case NativeFormat::kMjpeg: return PixelFormat::kJpeg;
    case NativeFormat::kBggr8: return PixelFormat::kBayerBggr;
    case NativeFormat::kGbrg8: return PixelFormat::kBayerGbrg;
    case NativeFormat::kGrbg8: return PixelFormat::kBayerGrbg;
    case NativeFormat::kRggb8: return PixelFormat::kBayerRggb;
  }
  return PixelFormat::kRgb888;
}

PixelFormat DeliveredFormat(NativeFormat format, bool keep_raw) {
  if (format == NativeFormat::kGrey) return PixelFormat::kGray8;
  if (format == NativeFormat::kY16) return PixelFormat::kGray16;
  if (keep_raw && format != NativeFormat::kBgr24) return ModeFormat(format);
  return PixelFormat::kRgb888;
}

void Yuv422ToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, bool uyvy, const YuvSpec& spec,
                 std::uint8_t* dst, std::size_t dst_stride) {
  const YuvCoefficients c = Coefficients(spec);
  const Yuv422Coefficients k{c.y_offset, c.y_scale, c.rv, c.gu, c.gv, c.bu};
  auto rows = [&](const cv::Range& range) {
    Yuv422ToRgbRows(src, src_stride, width, range.start, range.end, uyvy, k, dst, dst_stride);
  };
  // Row bands on OpenCV's thread pool (as its own cvtColor does) for large frames; a VGA frame is about
  // 0.1 ms of SIMD work, less than waking the pool's threads costs.
  if (static_cast<long>(width) * height >= 1280L * 720)
    cv::parallel_for_(cv::Range(0, height), rows, height / 64.0);
  else
    rows(cv::Range(0, height));
}

void DemosaicToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, PixelFormat pattern,
                   std::uint8_t* dst, std::size_t dst_stride) {
  const int code = BayerCode(pattern);
  Require(width >= 2 && height >= 2, "size", "a Bayer mosaic of at least 2x2 pixels");
  const cv::Mat in(height, width, CV_8UC1, const_cast<std::uint8_t*>(src), src_stride);
  cv::Mat out(height, width, CV_8UC3, dst, dst_stride);
  cv::cvtColor(in, out, code);  // writes into dst: same size and type
}

Frame Decode(const RawImage& raw, const YuvSpec& yuv, bool keep_raw, StreamType stream) {
  Require(raw.data != nullptr && raw.width > 0 && raw.height > 0, "frame", "a captured buffer with a size");
  const PixelFormat out_format = DeliveredFormat(raw.format, keep_raw);
  std::uint8_t* pixels = nullptr;

  if (raw.format == NativeFormat::kMjpeg) {
    Require(raw.bytes > 2, "frame", "a JPEG image, got " + std::to_string(raw.bytes) + " bytes");
    if (keep_raw) {
      Frame f;
      f.stream = stream;
      f.format = PixelFormat::kJpeg;
      f.width = raw.width;
      f.height = raw.height;
      f.stride = raw.bytes;  // the compressed size (Frame::Mat and numpy show a 1-D byte array)
      std::shared_ptr<std::uint8_t[]> copy(new std::uint8_t[raw.bytes]);
      std::memcpy(copy.get(), raw.data, raw.bytes);
      f.data = std::shared_ptr<const std::uint8_t>(copy, copy.get());
      return f;
    }
    const cv::Mat encoded(1, static_cast<int>(raw.bytes), CV_8UC1, const_cast<std::uint8_t*>(raw.data));
    const cv::Mat bgr = cv::imdecode(encoded, cv::IMREAD_COLOR);
    Require(!bgr.empty(), "frame", "a decodable JPEG (corrupt MJPEG frame of " + std::to_string(raw.bytes) + " bytes)");
    Require(bgr.cols == raw.width && bgr.rows == raw.height, "frame",
            "a JPEG of " + std::to_string(raw.width) + "x" + std::to_string(raw.height) + ", got " +
                std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
    Frame f = AllocateFrame(stream, PixelFormat::kRgb888, raw.width, raw.height, &pixels);
    cv::Mat out(raw.height, raw.width, CV_8UC3, pixels, f.stride);
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    return f;
  }

  const std::size_t row_bytes = static_cast<std::size_t>(raw.width) * BytesPerNativePixel(raw.format);
  Require(raw.stride >= row_bytes, "frame", "a row stride of at least " + std::to_string(row_bytes) + " bytes");
  const std::size_t needed = raw.stride * static_cast<std::size_t>(raw.height - 1) + row_bytes;
  Require(raw.bytes >= needed, "frame",
          std::to_string(needed) + " bytes for " + std::to_string(raw.width) + "x" + std::to_string(raw.height) +
              ", got " + std::to_string(raw.bytes) + " (short frame)");
  if ((raw.format == NativeFormat::kYuyv || raw.format == NativeFormat::kUyvy))
    Require(raw.width % 2 == 0, "width", "an even width for 4:2:2 YUV");

  Frame f = AllocateFrame(stream, out_format, raw.width, raw.height, &pixels);
  if (out_format == ModeFormat(raw.format) && raw.format != NativeFormat::kBgr24) {
    CopyRows(raw, row_bytes, pixels);  // GREY, Y16, RGB24, and raw YUYV / UYVY / Bayer
    return f;
  }
  switch (raw.format) {
    case NativeFormat::kYuyv:
    case NativeFormat::kUyvy:
      Yuv422ToRgb(raw.data, raw.stride, raw.width, raw.height, raw.format == NativeFormat::kUyvy, yuv, pixels,
                  f.stride);
      break;
    case NativeFormat::kBgr24: {
      const cv::Mat in(raw.height, raw.width, CV_8UC3, const_cast<std::uint8_t*>(raw.data), raw.stride);
      cv::Mat out(raw.height, raw.width, CV_8UC3, pixels, f.stride);
      cv::cvtColor(in, out, cv::COLOR_BGR2RGB);
      break;
    }
    default:
      DemosaicToRgb(raw.data, raw.stride, raw.width, raw.height, ModeFormat(raw.format), pixels, f.stride);
      break;
  }
  return f;
}

}  // namespace stereorig::devices::v4l2
