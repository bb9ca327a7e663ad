#pragma once
// V4L2 fourccs <-> the formats stereorig decodes (v4l2_decode.h), their names, and the colour encoding a
// driver reports for a format.
#include <cstdint>
#include <optional>
#include <string>

#include <linux/videodev2.h>

#include "devices/v4l2/v4l2_decode.h"

namespace stereorig::devices::v4l2 {

// nullopt for a fourcc stereorig cannot decode (those formats are not listed as modes).
std::optional<NativeFormat> FromFourcc(std::uint32_t fourcc);
std::uint32_t ToFourcc(NativeFormat format);
// "YUYV", "MJPG", "Y16 ", ... as printed by v4l2-ctl, trailing blanks removed ("Y16").
std::string FourccName(std::uint32_t fourcc);
// A `format=` option: a V4L2 fourcc name (YUYV, UYVY, GREY, Y16, RGB3, BGR3, MJPG, JPEG, BA81, GBRG, GRBG,
// RGGB; any case; also the V4L2 macro names RGB24, BGR24, MJPEG, SBGGR8, ...) or a stereorig format name
// (yuyv, yuv422, gray8, gray16, rgb888, jpeg, bayer_*). Throws InvalidArgument listing them.
NativeFormat ParseFormatOption(const std::string& text, const std::string& uri);
// The 4:2:2 decode from the format the driver applied: its ycbcr_enc and quantization, with V4L2's defaults
// for a colourspace where the driver leaves them 0 (V4L2_MAP_YCBCR_ENC_DEFAULT / _QUANTIZATION_DEFAULT).
YuvSpec YuvSpecOf(const v4l2_pix_format& format);

}  // namespace stereorig::devices::v4l2
