// The V4L2 backend's host-testable half: pixel decoders against independent formulas and OpenCV, fourcc and
// option parsing, the colour encodings a driver reports, control names, and clean errors without a device.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include <linux/videodev2.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/v4l2/v4l2_controls.h"
#include "devices/v4l2/v4l2_decode.h"
#include "devices/v4l2/v4l2_formats.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices::v4l2 {
namespace {

// A deterministic 4:2:2 buffer with every Y, U, V value range covered (including out-of-gamut ones).
std::vector<std::uint8_t> Yuv422Pattern(int width, int height, std::size_t stride) {
  std::vector<std::uint8_t> buf(stride * height, 0xEE);  // padding bytes must not be read as pixels
  for (int r = 0; r < height; ++r)
    for (int i = 0; i < width * 2; ++i)
      buf[r * stride + i] = static_cast<std::uint8_t>((r * 37 + i * 11 + (i % 4) * 53) & 0xff);
  return buf;
}

// The textbook Y'CbCr -> R'G'B' in double precision (Poynton, "Digital Video and HD", eqs. for BT.601 / 709).
cv::Vec3b Reference(int y, int cb, int cr, bool bt709, bool full) {
  const double kr = bt709 ? 0.2126 : 0.299, kb = bt709 ? 0.0722 : 0.114, kg = 1 - kr - kb;
  const double yn = full ? y / 255.0 : (y - 16) / 219.0;
  const double pb = full ? (cb - 128) / 255.0 : (cb - 128) / 224.0;
  const double pr = full ? (cr - 128) / 255.0 : (cr - 128) / 224.0;
  const double r = yn + 2 * (1 - kr) * pr;
  const double b = yn + 2 * (1 - kb) * pb;
  const double g = (yn - kr * r - kb * b) / kg;
  auto q = [](double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return {q(r), q(g), q(b)};
}

class Yuv422 : public ::testing::TestWithParam<std::tuple<bool, bool, bool>> {};

TEST_P(Yuv422, MatchesTheTextbookFormulaWithinOneLevel) {
  const auto [uyvy, bt709, full] = GetParam();
  const int w = 64, h = 16;
  const std::size_t stride = w * 2 + 12;
  const std::vector<std::uint8_t> src = Yuv422Pattern(w, h, stride);
  RawImage raw{src.data(), src.size(), w, h, stride, uyvy ? NativeFormat::kUyvy : NativeFormat::kYuyv};
  YuvSpec spec;
  spec.bt709 = bt709;
  spec.full_range = full;
  const Frame f = Decode(raw, spec, false, StreamType::kColor);
  ASSERT_EQ(f.format, PixelFormat::kRgb888);
  ASSERT_EQ(f.width, w);
  const cv::Mat rgb = f.Mat();
  int worst = 0;
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* m = &src[r * stride + (x / 2) * 4];
      const int y = uyvy ? m[x % 2 ? 3 : 1] : m[x % 2 ? 2 : 0];
      const int cb = uyvy ? m[0] : m[1], cr = uyvy ? m[2] : m[3];
      const cv::Vec3b want = Reference(y, cb, cr, bt709, full), got = rgb.at<cv::Vec3b>(r, x);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(want[c]) - int(got[c])));
    }
  EXPECT_LE(worst, 1);
}

INSTANTIATE_TEST_SUITE_P(AllLayoutsMatricesRanges, Yuv422,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool(), ::testing::Bool()));

TEST(Yuv422Decode, AgreesWithOpenCvBt601LimitedRange) {
  // OpenCV's 4:2:2 conversions are BT.601 with limited range (its own fixed-point rounding: within 2). It
  // clamps Y' below 16 to 16 first, so the pattern keeps Y' in the legal 16..235.
  const int w = 320, h = 40;
  for (bool uyvy : {false, true}) {
    std::vector<std::uint8_t> src = Yuv422Pattern(w, h, w * 2);
    for (std::size_t i = uyvy ? 1 : 0; i < src.size(); i += 2)
      src[i] = static_cast<std::uint8_t>(16 + src[i] * 219 / 255);
    RawImage raw{src.data(),
                 src.size(),
                 w,
                 h,
                 static_cast<std::size_t>(w * 2),
                 uyvy ? NativeFormat::kUyvy : NativeFormat::kYuyv};
    const Frame f = Decode(raw, YuvSpec{}, false, StreamType::kColor);
    cv::Mat cv_rgb;
    cv::cvtColor(cv::Mat(h, w, CV_8UC2, src.data()), cv_rgb, uyvy ? cv::COLOR_YUV2RGB_UYVY : cv::COLOR_YUV2RGB_YUYV);
    cv::Mat diff;
    cv::absdiff(f.Mat(), cv_rgb, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, 2) << (uyvy ? "UYVY" : "YUYV");
  }
}

TEST(Yuv422Decode, RawKeepsTheBytesAndOddWidthIsRefused) {
  const int w = 8, h = 2;
  std::vector<std::uint8_t> src = Yuv422Pattern(w, h, w * 2);
  RawImage raw{src.data(), src.size(), w, h, static_cast<std::size_t>(w * 2), NativeFormat::kYuyv};
  const Frame f = Decode(raw, YuvSpec{}, true, StreamType::kColor);
  EXPECT_EQ(f.format, PixelFormat::kYuyv);
  EXPECT_EQ(std::memcmp(f.data.get(), src.data(), src.size()), 0);
  raw.width = 7;
  EXPECT_THROW(Decode(raw, YuvSpec{}, false, StreamType::kColor), InvalidArgument);
}

// An RGB image of 8x8 blocks of constant colour, and its Bayer mosaic for a 2x2 pattern like "RGGB".
cv::Mat Blocks(int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) {
      const int b = (r / 8) * 7 + (x / 8);
      img.at<cv::Vec3b>(r, x) =
          cv::Vec3b(static_cast<std::uint8_t>(b * 53 % 256), static_cast<std::uint8_t>(b * 97 % 256),
                    static_cast<std::uint8_t>(b * 31 % 256));
    }
  return img;
}

cv::Mat Mosaic(const cv::Mat& rgb, const char* pattern) {
  cv::Mat m(rgb.rows, rgb.cols, CV_8UC1);
  for (int r = 0; r < rgb.rows; ++r)
    for (int x = 0; x < rgb.cols; ++x) {
      const char c = pattern[(r % 2) * 2 + (x % 2)];
      m.at<std::uint8_t>(r, x) = rgb.at<cv::Vec3b>(r, x)[c == 'R' ? 0 : c == 'G' ? 1 : 2];
    }
  return m;
}

TEST(BayerDecode, EveryPatternRestoresConstantBlocksExactly) {
  const struct {
    NativeFormat native;
    PixelFormat format;
    const char* pattern;
  } cases[] = {{NativeFormat::kRggb8, PixelFormat::kBayerRggb, "RGGB"},
               {NativeFormat::kBggr8, PixelFormat::kBayerBggr, "BGGR"},
               {NativeFormat::kGrbg8, PixelFormat::kBayerGrbg, "GRBG"},
               {NativeFormat::kGbrg8, PixelFormat::kBayerGbrg, "GBRG"}};
  const cv::Mat truth = Blocks(56, 48);
  for (const auto& c : cases) {
    const cv::Mat mosaic = Mosaic(truth, c.pattern);
    RawImage raw{mosaic.data, mosaic.total(), mosaic.cols, mosaic.rows, mosaic.step, c.native};
    EXPECT_EQ(ModeFormat(c.native), c.format);
    const Frame f = Decode(raw, YuvSpec{}, false, StreamType::kColor);
    const cv::Mat rgb = f.Mat();
    int wrong = 0;
    // Bilinear demosaic is exact where its 3x3 neighbourhood lies inside one block.
    for (int r = 0; r < truth.rows; ++r)
      for (int x = 0; x < truth.cols; ++x) {
        if (r % 8 == 0 || r % 8 == 7 || x % 8 == 0 || x % 8 == 7) continue;
        if (rgb.at<cv::Vec3b>(r, x) != truth.at<cv::Vec3b>(r, x)) ++wrong;
      }
    EXPECT_EQ(wrong, 0) << c.pattern;
    const Frame kept = Decode(raw, YuvSpec{}, true, StreamType::kColor);
    EXPECT_EQ(kept.format, c.format);
    EXPECT_EQ(cv::norm(kept.Mat(), mosaic, cv::NORM_INF), 0) << c.pattern;
  }
  std::uint8_t px[4] = {0, 0, 0, 0};
  EXPECT_THROW(DemosaicToRgb(px, 2, 2, 2, PixelFormat::kRgb888, px, 6), InvalidArgument);
}

TEST(PlainFormats, GreyY16RgbAndBgrAreCopiedExactlyDespiteRowPadding) {
  const int w = 10, h = 3;
  const std::size_t stride = 40;  // wider than any row: the padding must be dropped
  std::vector<std::uint8_t> src(stride * h);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<std::uint8_t>(i * 7 + 3);
  const struct {
    NativeFormat native;
    PixelFormat out;
    int bpp;
  } cases[] = {{NativeFormat::kGrey, PixelFormat::kGray8, 1},
               {NativeFormat::kY16, PixelFormat::kGray16, 2},
               {NativeFormat::kRgb24, PixelFormat::kRgb888, 3},
               {NativeFormat::kBgr24, PixelFormat::kRgb888, 3}};
  for (const auto& c : cases) {
    RawImage raw{src.data(), src.size(), w, h, stride, c.native};
    for (bool keep_raw : {false, true}) {
      const Frame f = Decode(raw, YuvSpec{}, keep_raw, StreamType::kIr);
      ASSERT_EQ(f.format, c.out);
      ASSERT_EQ(f.stride, static_cast<std::size_t>(w * c.bpp));
      for (int r = 0; r < h; ++r)
        for (int i = 0; i < w * c.bpp; ++i) {
          int j = i;
          if (c.native == NativeFormat::kBgr24) j = (i / 3) * 3 + (2 - i % 3);  // B and R swapped
          ASSERT_EQ(f.data.get()[r * f.stride + i], src[r * stride + j]) << r << "," << i;
        }
    }
  }
  EXPECT_EQ(
      Decode(RawImage{src.data(), src.size(), w, h, stride, NativeFormat::kY16}, YuvSpec{}, false, StreamType::kIr)
          .Mat()
          .type(),
      CV_16UC1);
  // A short buffer (a truncated USB transfer) is refused, not read past.
  RawImage short_frame{src.data(), stride * (h - 1) + w, w, h, stride, NativeFormat::kRgb24};
  EXPECT_THROW(Decode(short_frame, YuvSpec{}, false, StreamType::kColor), InvalidArgument);
}

TEST(MjpegDecode, DecodesToRgbKeepsRawAndRefusesCorruptOrMissizedFrames) {
  cv::Mat truth(48, 64, CV_8UC3);  // smooth RGB ramps: JPEG keeps them to within a few levels
  for (int r = 0; r < truth.rows; ++r)
    for (int x = 0; x < truth.cols; ++x)
      truth.at<cv::Vec3b>(r, x) =
          cv::Vec3b(static_cast<std::uint8_t>(40 + 3 * x), static_cast<std::uint8_t>(200 - 2 * r),
                    static_cast<std::uint8_t>(60 + x + r));
  cv::Mat bgr;
  cv::cvtColor(truth, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100}));
  RawImage raw{jpeg.data(), jpeg.size(), 64, 48, 0, NativeFormat::kMjpeg};
  const Frame f = Decode(raw, YuvSpec{}, false, StreamType::kColor);
  ASSERT_EQ(f.format, PixelFormat::kRgb888);
  cv::Mat diff;
  cv::absdiff(f.Mat(), truth, diff);
  EXPECT_LT(cv::mean(diff.reshape(1))[0], 2.0);  // JPEG is lossy: RGB order and content, not bit-exactness
  double worst = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
  EXPECT_LT(worst, 12);  // a swapped R and B would be off by up to 150

  const Frame kept = Decode(raw, YuvSpec{}, true, StreamType::kColor);
  EXPECT_EQ(kept.format, PixelFormat::kJpeg);
  ASSERT_EQ(kept.stride, jpeg.size());
  EXPECT_EQ(std::memcmp(kept.data.get(), jpeg.data(), jpeg.size()), 0);

  RawImage wrong_size = raw;
  wrong_size.width = 640;
  EXPECT_THROW(Decode(wrong_size, YuvSpec{}, false, StreamType::kColor), InvalidArgument);
  std::vector<std::uint8_t> garbage(500, 0x55);
  EXPECT_THROW(Decode(RawImage{garbage.data(), garbage.size(), 64, 48, 0, NativeFormat::kMjpeg}, YuvSpec{}, false,
                      StreamType::kColor),
               InvalidArgument);
}

TEST(V4l2Formats, FourccsNamesAndOptions) {
  EXPECT_EQ(FourccName(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(FourccName(V4L2_PIX_FMT_Y16), "Y16");
  EXPECT_EQ(FromFourcc(V4L2_PIX_FMT_MJPEG), NativeFormat::kMjpeg);
  EXPECT_EQ(FromFourcc(V4L2_PIX_FMT_JPEG), NativeFormat::kMjpeg);
  EXPECT_EQ(FromFourcc(V4L2_PIX_FMT_SGRBG8), NativeFormat::kGrbg8);
  EXPECT_FALSE(FromFourcc(V4L2_PIX_FMT_NV12).has_value());
  EXPECT_EQ(ToFourcc(NativeFormat::kBggr8), V4L2_PIX_FMT_SBGGR8);
  EXPECT_EQ(ParseFormatOption("YUYV", "u"), NativeFormat::kYuyv);
  EXPECT_EQ(ParseFormatOption("mjpg", "u"), NativeFormat::kMjpeg);
  EXPECT_EQ(ParseFormatOption("MJPEG", "u"), NativeFormat::kMjpeg);
  EXPECT_EQ(ParseFormatOption("BGR3", "u"), NativeFormat::kBgr24);
  EXPECT_EQ(ParseFormatOption("rgb24", "u"), NativeFormat::kRgb24);
  EXPECT_EQ(ParseFormatOption("Y16", "u"), NativeFormat::kY16);
  EXPECT_EQ(ParseFormatOption("BA81", "u"), NativeFormat::kBggr8);
  EXPECT_EQ(ParseFormatOption("bayer_rggb", "u"), NativeFormat::kRggb8);
  EXPECT_EQ(ParseFormatOption("gray8", "u"), NativeFormat::kGrey);
  try {
    ParseFormatOption("NV12", "v4l2:///dev/video0");
    FAIL() << "NV12 is not decoded";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("YUYV"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("v4l2:///dev/video0"), std::string::npos) << e.what();
  }
  EXPECT_EQ(DeliveredFormat(NativeFormat::kYuyv, false), PixelFormat::kRgb888);
  EXPECT_EQ(DeliveredFormat(NativeFormat::kMjpeg, true), PixelFormat::kJpeg);
  EXPECT_EQ(DeliveredFormat(NativeFormat::kBgr24, true), PixelFormat::kRgb888);
  EXPECT_EQ(DeliveredFormat(NativeFormat::kGrey, false), PixelFormat::kGray8);
  EXPECT_EQ(DeliveredFormat(NativeFormat::kY16, true), PixelFormat::kGray16);
}

TEST(V4l2Formats, ColourEncodingFollowsTheDriverAndV4l2Defaults) {
  v4l2_pix_format pix{};
  pix.colorspace = V4L2_COLORSPACE_SRGB;  // what UVC and vivid report: BT.601, limited range by default
  YuvSpec s = YuvSpecOf(pix);
  EXPECT_FALSE(s.bt709);
  EXPECT_FALSE(s.full_range);
  pix.colorspace = V4L2_COLORSPACE_REC709;
  EXPECT_TRUE(YuvSpecOf(pix).bt709);
  pix.colorspace = V4L2_COLORSPACE_JPEG;  // JFIF: full range
  EXPECT_TRUE(YuvSpecOf(pix).full_range);
  pix.colorspace = V4L2_COLORSPACE_SRGB;
  pix.quantization = V4L2_QUANTIZATION_FULL_RANGE;
  pix.ycbcr_enc = V4L2_YCBCR_ENC_709;
  s = YuvSpecOf(pix);
  EXPECT_TRUE(s.bt709);
  EXPECT_TRUE(s.full_range);
}

TEST(V4l2Controls, DriverNamesBecomeSnakeCase) {
  EXPECT_EQ(SnakeCase("Test Pattern"), "test_pattern");
  EXPECT_EQ(SnakeCase("Exposure, Auto"), "exposure_auto");
  EXPECT_EQ(SnakeCase("White Balance Temperature"), "white_balance_temperature");
  EXPECT_EQ(SnakeCase("Exposure (Absolute)"), "exposure_absolute");
  EXPECT_EQ(SnakeCase("  "), "control");
}

TEST(V4l2Backend, CleanErrorsWithoutADevice) {
  EXPECT_THROW(OpenDevice("v4l2:///dev/video97"), DeviceError);
  try {
    OpenDevice("v4l2:///dev/null");
    FAIL() << "/dev/null opened as a camera";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("not a V4L2 device"), std::string::npos) << e.what();
  }
  EXPECT_THROW(OpenDevice("v4l2:///dev/video97?sped=2"), InvalidArgument);
  EXPECT_THROW(OpenDevice("v4l2:///dev/video97", {{"buffers", "1"}}), InvalidArgument);
  EXPECT_THROW(OpenDevice("v4l2:///dev/video97", {{"format", "NV12"}}), InvalidArgument);
  EXPECT_THROW(OpenDevice("v4l2:///dev/video97", {{"yuv_range", "tv"}}), InvalidArgument);
  EXPECT_THROW(OpenDevice("v4l2://dev/video0"), InvalidArgument);  // two slashes: a relative path
  bool listed = false;
  for (const BackendInfo& b : Backends()) listed |= b.scheme == "v4l2" && b.available;
  EXPECT_TRUE(listed);
  EXPECT_NO_THROW(ListDevices());
}

}  // namespace
}  // namespace stereorig::devices::v4l2
