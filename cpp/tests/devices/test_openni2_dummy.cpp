// The OpenNI2 backend against Debian's own libDummyDevice (opened by the URI "Dummy", never enumerated):
// depth 320x240 DEPTH_1_MM and RGB888 at 30 fps, frame k stamped k * 33000 us, a disc moving over a black
// image whose first depth row is 2000 mm and whose first colour pixel is blue. It crashes the process at
// shutdown if its stream threads are still alive: these tests exit normally only if the backend waits
// them out.
#include <gtest/gtest.h>

#include <string>

#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"

namespace stereorig {
namespace {

const char* kUri = "openni2://Dummy";

TEST(Openni2Dummy, OpensByUriWithItsModes) {
  // Not enumerated: OpenNI2 only finds it when asked by name (and lists it from then on, while initialized).
  for (const DeviceInfo& info : ListDevices()) EXPECT_NE(info.uri, kUri);
  std::unique_ptr<Device> d = OpenDevice(kUri);
  EXPECT_EQ(d->Info().uri, kUri);
  EXPECT_EQ(d->Info().backend, "openni2");
  const StreamInfo* depth = d->Info().Find(StreamType::kDepth);
  const StreamInfo* color = d->Info().Find(StreamType::kColor);
  ASSERT_TRUE(depth && color);
  EXPECT_EQ(d->Info().Find(StreamType::kIr), nullptr);
  EXPECT_EQ(depth->modes, (std::vector<VideoMode>{{320, 240, 30, PixelFormat::kDepth1mm}}));
  EXPECT_EQ(color->modes, (std::vector<VideoMode>{{320, 240, 30, PixelFormat::kRgb888}}));
}

TEST(Openni2Dummy, StreamsDepthAndColor) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  d->Start(StartOptions{});  // default: depth and colour
  const auto modes = d->ActiveModes();
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_EQ(modes.at(StreamType::kDepth), (VideoMode{320, 240, 30, PixelFormat::kDepth1mm}));
  std::map<StreamType, std::int64_t> last;
  for (int i = 0; i < 3; ++i) {
    const std::optional<FrameSet> set = d->Read(2.0);
    ASSERT_TRUE(set.has_value());
    EXPECT_EQ(set->index, i);
    ASSERT_EQ(set->frames.size(), 2u);
    for (const Frame& f : set->frames) {
      EXPECT_EQ(f.width, 320);
      EXPECT_EQ(f.height, 240);
      EXPECT_EQ(f.timestamp, static_cast<double>(static_cast<std::uint64_t>(f.index) * 33000) * 1e-6);
      if (last.count(f.stream)) EXPECT_GT(f.index, last[f.stream]);
      last[f.stream] = f.index;
      const cv::Mat m = f.Mat();
      if (f.stream == StreamType::kDepth) {
        EXPECT_EQ(f.format, PixelFormat::kDepth1mm);
        ASSERT_EQ(m.type(), CV_16UC1);
        EXPECT_EQ(cv::countNonZero(m.row(0) != 2000), 0);
      } else {
        EXPECT_EQ(f.format, PixelFormat::kRgb888);
        ASSERT_EQ(m.type(), CV_8UC3);
        EXPECT_EQ(m.at<cv::Vec3b>(0, 0)[2], 255);  // blue
      }
    }
  }
  EXPECT_EQ(d->Stats().dropped, 0);
}

// Software mirroring (the Dummy has no mirroring property): the blue pixel moves to the right end.
TEST(Openni2Dummy, MirrorsInSoftware) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  StartOptions o;
  o.streams[StreamType::kColor] = ModeRequest{};
  o.mirror = true;
  d->Start(o);
  const std::optional<FrameSet> set = d->Read(2.0);
  ASSERT_TRUE(set.has_value());
  const cv::Mat m = set->frames[0].Mat();
  EXPECT_EQ(m.at<cv::Vec3b>(0, 319)[2], 255);
}

TEST(Openni2Dummy, UnsupportedFeaturesAreDeviceErrors) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  StartOptions o;
  o.registration = true;
  EXPECT_THROW(d->Start(o), DeviceError);
  EXPECT_THROW(d->Intrinsics(StreamType::kDepth), DeviceError);  // no field of view reported
  EXPECT_THROW(d->Intrinsics(StreamType::kIr), InvalidArgument);
  o.registration = false;
  o.streams[StreamType::kDepth] = ModeRequest{640, 480, 0, std::nullopt};
  EXPECT_THROW(d->Start(o), DeviceError);
}

// Open, stream, close: OpenNI2 is shut down (its drivers unloaded) each time. The Dummy's threads would
// crash the process here if they outlived their streams.
TEST(Openni2Dummy, CloseAndReopenWithoutCrashingAtShutdown) {
  for (int round = 0; round < 2; ++round) {
    std::unique_ptr<Device> d = OpenDevice(kUri);
    d->Start(StartOptions{});
    ASSERT_TRUE(d->Read(2.0).has_value());
    d->Close();
  }
  // Stop right after Start (before the Dummy's threads ran), then destroy.
  std::unique_ptr<Device> d = OpenDevice(kUri);
  d->Start(StartOptions{});
  d->Stop();
  d.reset();
}

}  // namespace
}  // namespace stereorig
