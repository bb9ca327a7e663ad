#pragma once
// Decoders of the V4L2 pixel formats stereorig reads, from one captured buffer to a Frame it owns: 4:2:2 YUV
// (BT.601 / BT.709, limited or full range, as the driver reports the format), GREY, Y16, RGB24, BGR24, MJPEG
// (cv::imdecode) and the four 8-bit Bayer mosaics (OpenCV's bilinear demosaic). No V4L2 header here: the
// formats are our own enum (v4l2_formats.h maps fourccs to it), so these run and are tested anywhere.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stereorig/devices/device.h"

namespace stereorig::devices::v4l2 {

enum class NativeFormat { kYuyv, kUyvy, kGrey, kY16, kRgb24, kBgr24, kMjpeg, kBggr8, kGbrg8, kGrbg8, kRggb8 };

// How 4:2:2 Y'CbCr is turned into R'G'B': the matrix (Kr, Kb) and the quantization range.
struct YuvSpec {
  bool bt709 = false;       // false: BT.601 (Kr 0.299, Kb 0.114); true: BT.709 (Kr 0.2126, Kb 0.0722)
  bool full_range = false;  // false: Y' 16..235, Cb Cr 16..240 (V4L2's default for Y'CbCr); true: 0..255
};

// One captured image as the driver delivered it.
struct RawImage {
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;  // bytes used (JPEG: the compressed size)
  int width = 0;
  int height = 0;
  std::size_t stride = 0;  // bytes per row (uncompressed formats)
  NativeFormat format = NativeFormat::kYuyv;
};

// The stereorig format of a native mode as listed in VideoMode (kYuyv, kYuv422 for UYVY, kGray8, kGray16,
// kRgb888 for RGB24 and BGR24, kJpeg, kBayer*).
PixelFormat ModeFormat(NativeFormat format);
// What Decode delivers: kGray8 / kGray16 for grey sources, else kRgb888; with keep_raw the native layout where
// stereorig has one (YUYV, UYVY, MJPEG, Bayer; BGR24 is always swapped to RGB).
PixelFormat DeliveredFormat(NativeFormat format, bool keep_raw);

// Decodes (or, for raw and RGB/grey formats, copies) `raw` into a new Frame of `stream`. Throws
// InvalidArgument when the buffer is too small for the size and format, or the JPEG does not decode to
// width x height; the capture loop skips such frames.
Frame Decode(const RawImage& raw, const YuvSpec& yuv, bool keep_raw, StreamType stream);

// The building blocks, exposed for the tests.
void Yuv422ToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, bool uyvy, const YuvSpec& spec,
                 std::uint8_t* dst, std::size_t dst_stride);
// 8-bit Bayer mosaic (`pattern` names the colours of its top-left 2x2 block, row by row) to RGB888.
void DemosaicToRgb(const std::uint8_t* src, std::size_t src_stride, int width, int height, PixelFormat pattern,
                   std::uint8_t* dst, std::size_t dst_stride);

}  // namespace stereorig::devices::v4l2
