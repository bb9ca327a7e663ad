#include "devices/v4l2/v4l2_formats.h"

#include <cctype>

#include "stereorig/core/error.h"

namespace stereorig::devices::v4l2 {
namespace {

struct FormatEntry {
  NativeFormat format;
  std::uint32_t fourcc;
  const char* alias;  // the videodev2.h macro's suffix
};
const FormatEntry kFormats[] = {
    {NativeFormat::kYuyv, V4L2_PIX_FMT_YUYV, "YUYV"},      {NativeFormat::kUyvy, V4L2_PIX_FMT_UYVY, "UYVY"},
    {NativeFormat::kMjpeg, V4L2_PIX_FMT_MJPEG, "MJPEG"},   {NativeFormat::kRgb24, V4L2_PIX_FMT_RGB24, "RGB24"},
    {NativeFormat::kBgr24, V4L2_PIX_FMT_BGR24, "BGR24"},   {NativeFormat::kGrey, V4L2_PIX_FMT_GREY, "GREY"},
    {NativeFormat::kY16, V4L2_PIX_FMT_Y16, "Y16"},         {NativeFormat::kBggr8, V4L2_PIX_FMT_SBGGR8, "SBGGR8"},
    {NativeFormat::kGbrg8, V4L2_PIX_FMT_SGBRG8, "SGBRG8"}, {NativeFormat::kGrbg8, V4L2_PIX_FMT_SGRBG8, "SGRBG8"},
    {NativeFormat::kRggb8, V4L2_PIX_FMT_SRGGB8, "SRGGB8"},
};

std::string Upper(const std::string& s) {
  std::string out;
  for (char c : s) out += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

std::optional<NativeFormat> FromFourcc(std::uint32_t fourcc) {
  if (fourcc == V4L2_PIX_FMT_JPEG) return NativeFormat::kMjpeg;  // some UVC drivers call MJPEG "JPEG"
  for (const FormatEntry& f : kFormats)
    if (f.fourcc == fourcc) return f.format;
  return std::nullopt;
}

std::uint32_t ToFourcc(NativeFormat format) {
  for (const FormatEntry& f : kFormats)
    if (f.format == format) return f.fourcc;
  return 0;
}

std::string FourccName(std::uint32_t fourcc) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    s += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

NativeFormat ParseFormatOption(const std::string& text, const std::string& uri) {
  const std::string up = Upper(text);
  for (const FormatEntry& f : kFormats)
    if (up == FourccName(f.fourcc) || up == f.alias || (f.format == NativeFormat::kMjpeg && up == "JPEG"))
      return f.format;
  if (text == "yuyv") return NativeFormat::kYuyv;
  if (text == "yuv422") return NativeFormat::kUyvy;
  if (text == "gray8" || text == "grey8") return NativeFormat::kGrey;
  if (text == "gray16" || text == "grey16") return NativeFormat::kY16;
  if (text == "rgb888") return NativeFormat::kRgb24;
  if (text == "jpeg") return NativeFormat::kMjpeg;
  if (text == "bayer_bggr") return NativeFormat::kBggr8;
  if (text == "bayer_gbrg") return NativeFormat::kGbrg8;
  if (text == "bayer_grbg") return NativeFormat::kGrbg8;
  if (text == "bayer_rggb") return NativeFormat::kRggb8;
  std::string names;
  for (const FormatEntry& f : kFormats) names += (names.empty() ? "" : ", ") + FourccName(f.fourcc);
  throw InvalidArgument("format: expected a V4L2 pixel format stereorig decodes (" + names +
                        ") or a stereorig format name, got '" + text + "' (" + uri + ")");
}

YuvSpec YuvSpecOf(const v4l2_pix_format& format) {
  const auto colorspace = static_cast<v4l2_colorspace>(format.colorspace);
  std::uint32_t enc = format.ycbcr_enc;
  if (enc == V4L2_YCBCR_ENC_DEFAULT) enc = V4L2_MAP_YCBCR_ENC_DEFAULT(colorspace);
  std::uint32_t quant = format.quantization;
  if (quant == V4L2_QUANTIZATION_DEFAULT) quant = V4L2_MAP_QUANTIZATION_DEFAULT(false, colorspace, enc);
  YuvSpec spec;
  // BT.709 matrices (709 and its xvYCC variant); everything else decodes with BT.601, the usual webcam one.
  spec.bt709 = enc == V4L2_YCBCR_ENC_709 || enc == V4L2_YCBCR_ENC_XV709;
  spec.full_range = quant == V4L2_QUANTIZATION_FULL_RANGE;
  return spec;
}

}  // namespace stereorig::devices::v4l2
