// The backend-independent half of the device layer: URIs, options, mode selection, frame-set assembly,
// 4:2:2 colour conversion and the portable recording format.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/color_convert.h"
#include "devices/frame_assembler.h"
#include "devices/frames.h"
#include "devices/options.h"
#include "devices/uri.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"
#include "stereorig/devices/recording.h"

namespace stereorig {
namespace {

using devices::FrameAssembler;

TEST(DeviceUri, SplitsSchemeTargetAndQuery) {
  const devices::Uri u = devices::ParseUri("OpenNI2:///data/my%20file.oni?speed=2&loop");
  EXPECT_EQ(u.scheme, "openni2");
  EXPECT_EQ(u.target, "/data/my file.oni");
  EXPECT_EQ(u.query.at("speed"), "2");
  EXPECT_EQ(u.query.at("loop"), "1");
  EXPECT_EQ(devices::ParseUri("openni2://1d27/0601@2/5").target, "1d27/0601@2/5");
  EXPECT_EQ(devices::ParseUri("freenect://").target, "");
  EXPECT_THROW(devices::ParseUri("/dev/video0"), InvalidArgument);
  EXPECT_THROW(devices::ParseUri("openni2://x%2"), InvalidArgument);
}

TEST(DeviceOptions, TypedValuesAndUnknownNames) {
  const DeviceOptions opts{{"speed", "0.5"}, {"loop", "yes"}, {"n", "3"}, {"sped", "2"}};
  devices::OptionReader r(opts, "openni2:///x.oni");
  EXPECT_DOUBLE_EQ(r.Double("speed", 1), 0.5);
  EXPECT_TRUE(r.Bool("loop", false));
  EXPECT_EQ(r.Int("n", 0), 3);
  EXPECT_EQ(r.Int("absent", 7), 7);
  try {
    r.RequireAllUsed();
    FAIL() << "a misspelt option must be rejected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'sped'"), std::string::npos) << e.what();
  }
  const DeviceOptions bad{{"speed", "fast"}};
  devices::OptionReader rb(bad, "u");
  EXPECT_THROW(rb.Double("speed", 1), InvalidArgument);
}

TEST(DeviceModes, SelectsFirstMatchOrListsOffers) {
  const std::vector<VideoMode> modes{{640, 480, 30, PixelFormat::kDepth1mm},
                                     {320, 240, 60, PixelFormat::kDepth1mm},
                                     {640, 480, 30, PixelFormat::kDepth100um}};
  ModeRequest any;
  EXPECT_EQ(SelectMode(modes, any, "u", StreamType::kDepth), modes[0]);
  ModeRequest r;
  r.fps = 60;
  EXPECT_EQ(SelectMode(modes, r, "u", StreamType::kDepth), modes[1]);
  r = ModeRequest{};
  r.format = PixelFormat::kDepth100um;
  EXPECT_EQ(SelectMode(modes, r, "u", StreamType::kDepth), modes[2]);
  r.width = 1280;
  try {
    SelectMode(modes, r, "openni2://x", StreamType::kDepth);
    FAIL();
  } catch (const DeviceError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("openni2://x"), std::string::npos);
    EXPECT_NE(msg.find("320x240@60 depth_1mm"), std::string::npos) << msg;
  }
  EXPECT_EQ(PixelFormatFromName("yuv422"), PixelFormat::kYuv422);
  EXPECT_THROW(PixelFormatFromName("rgb"), InvalidArgument);
  EXPECT_EQ(StreamFromName("color"), StreamType::kColor);
  EXPECT_THROW(StreamFromName("audio"), InvalidArgument);
}

Frame TestFrame(StreamType s, std::int64_t index) {
  std::uint8_t* px;
  Frame f = devices::AllocateFrame(s, PixelFormat::kGray8, 4, 2, &px);
  px[0] = static_cast<std::uint8_t>(index);
  f.index = index;
  return f;
}

TEST(FrameAssembler, GroupsOneFramePerStream) {
  FrameAssembler a("test://");
  a.Reset({StreamType::kDepth, StreamType::kColor}, false, 4);
  a.Push(TestFrame(StreamType::kDepth, 0));
  a.Push(TestFrame(StreamType::kDepth, 1));  // replaces 0: the set is not complete yet
  a.Push(TestFrame(StreamType::kIr, 5));     // not started: ignored
  a.Push(TestFrame(StreamType::kColor, 0));
  const auto set = a.Pop(1.0);
  ASSERT_TRUE(set);
  EXPECT_EQ(set->index, 0);
  ASSERT_EQ(set->frames.size(), 2u);
  EXPECT_EQ(set->Find(StreamType::kDepth)->index, 1);
  EXPECT_EQ(set->Find(StreamType::kColor)->index, 0);
  EXPECT_EQ(set->Find(StreamType::kIr), nullptr);
  EXPECT_EQ(a.Stats().unpaired, 1);  // depth 0 never reached a set
}

TEST(FrameAssembler, QueueDropsOldestAndCounts) {
  FrameAssembler a("test://");
  a.Reset({StreamType::kDepth}, false, 2);
  for (int i = 0; i < 5; ++i) a.Push(TestFrame(StreamType::kDepth, i));
  EXPECT_EQ(a.Pop(0)->frames[0].index, 3);
  EXPECT_EQ(a.Pop(0)->frames[0].index, 4);
  const DeviceStats s = a.Stats();
  EXPECT_EQ(s.frame_sets, 5);
  EXPECT_EQ(s.dropped, 3);
  EXPECT_EQ(s.skipped, 0);
}

TEST(FrameAssembler, LatestModeKeepsNewestOnly) {
  FrameAssembler a("test://");
  a.Reset({StreamType::kDepth}, true, 16);
  for (int i = 0; i < 5; ++i) a.Push(TestFrame(StreamType::kDepth, i));
  const auto set = a.Pop(0);
  EXPECT_EQ(set->frames[0].index, 4);
  EXPECT_EQ(set->index, 4);
  EXPECT_EQ(a.Stats().skipped, 4);
  EXPECT_EQ(a.Stats().dropped, 0);
}

TEST(FrameAssembler, TimeoutFailureStopAndEnd) {
  FrameAssembler a("test://cam");
  EXPECT_THROW(a.Pop(0), DeviceError);  // never started
  a.Reset({StreamType::kDepth}, false, 4);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    a.Pop(0.05);
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("timeout"), std::string::npos);
  }
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(45));
  EXPECT_THROW(a.Pop(-1), InvalidArgument);

  // A failure from a driver thread wakes a waiting reader at once.
  std::thread unplug([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    a.Fail("device unplugged");
  });
  try {
    a.Pop(5.0);
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("test://cam: device unplugged"), std::string::npos);
  }
  unplug.join();

  a.Reset({StreamType::kDepth}, false, 4);
  a.Push(TestFrame(StreamType::kDepth, 0));
  a.Finish();
  EXPECT_TRUE(a.Pop(0));   // queued sets are still delivered
  EXPECT_FALSE(a.Pop(0));  // then the end
  a.Stop();
  EXPECT_THROW(a.Pop(0), DeviceError);
}

// Reference: the BT.601 full-range equations in floating point.
void ReferenceYuv(double y, double u, double v, double* rgb) {
  rgb[0] = y + 1.402 * (v - 128);
  rgb[1] = y - 0.344136 * (u - 128) - 0.714136 * (v - 128);
  rgb[2] = y + 1.772 * (u - 128);
  for (int c = 0; c < 3; ++c) rgb[c] = std::min(255.0, std::max(0.0, std::round(rgb[c])));
}

TEST(ColorConvert, UyvyAndYuyvMatchTheEquations) {
  const int w = 64, h = 3;
  cv::Mat uyvy(h, w, CV_8UC2), yuyv(h, w, CV_8UC2);
  cv::RNG rng(3);
  rng.fill(uyvy, cv::RNG::UNIFORM, 0, 256);
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; x += 2) {
      const std::uint8_t* s = uyvy.ptr<std::uint8_t>(r) + 2 * x;  // U Y0 V Y1
      std::uint8_t* d = yuyv.ptr<std::uint8_t>(r) + 2 * x;        // Y0 U Y1 V
      d[0] = s[1], d[1] = s[0], d[2] = s[3], d[3] = s[2];
    }
  cv::Mat a(h, w, CV_8UC3), b(h, w, CV_8UC3);
  devices::UyvyToRgb(uyvy.data, uyvy.step, w, h, a.data, a.step);
  devices::YuyvToRgb(yuyv.data, yuyv.step, w, h, b.data, b.step);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  int worst = 0;
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* s = uyvy.ptr<std::uint8_t>(r) + 2 * (x & ~1);
      double ref[3];
      ReferenceYuv(s[(x & 1) ? 3 : 1], s[0], s[2], ref);
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, static_cast<int>(std::abs(a.at<cv::Vec3b>(r, x)[c] - ref[c])));
    }
  EXPECT_LE(worst, 1);  // fixed-point rounding
}

TEST(DirectoryRecorder, WritesLosslessPngsAndTimestamps) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("stereorig_rec_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::vector<cv::Mat> depths, colors;
  {
    DirectoryRecorder rec(dir.string());
    for (int i = 0; i < 3; ++i) {
      std::uint8_t *dp, *cp;
      Frame d = devices::AllocateFrame(StreamType::kDepth, PixelFormat::kDepth1mm, 8, 6, &dp);
      Frame c = devices::AllocateFrame(StreamType::kColor, PixelFormat::kRgb888, 8, 6, &cp);
      cv::randu(d.Mat(), 0, 65535);
      cv::randu(c.Mat(), 0, 255);
      d.index = 10 + i, d.timestamp = 0.033333333 * i, d.host_time = 100.5 + i;
      c.index = 20 + i, c.timestamp = 0.033333333 * i + 0.001, c.host_time = 100.5 + i;
      depths.push_back(d.Mat().clone());
      colors.push_back(c.Mat().clone());
      FrameSet set;
      set.index = i;
      set.frames = {d, c};
      rec.Write(set);
    }
    rec.Close();
    EXPECT_EQ(rec.sets_written(), 3);
  }
  for (int i = 0; i < 3; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", i);
    const cv::Mat d = cv::imread((dir / "depth" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat bgr = cv::imread((dir / "color" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(d.type(), CV_16UC1);
    EXPECT_EQ(cv::norm(d, depths[i], cv::NORM_INF), 0);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    EXPECT_EQ(cv::norm(rgb, colors[i], cv::NORM_INF), 0);
  }
  std::ifstream csv(dir / "frames.csv");
  std::string header, row1, row2;
  std::getline(csv, header);
  std::getline(csv, row1);
  std::getline(csv, row2);
  EXPECT_EQ(header, "set,stream,index,timestamp,host_time,file");
  EXPECT_EQ(row1, "0,depth,10,0.000000000,100.500000000,depth/000000.png");
  EXPECT_EQ(row2, "0,color,20,0.001000000,100.500000000,color/000000.png");
  EXPECT_THROW(DirectoryRecorder again(dir.string()), DeviceError);  // never overwrite silently
  fs::remove_all(dir);
}

TEST(OpenDevice, UnknownBackendAndBadUri) {
  EXPECT_THROW(OpenDevice("nosuch://0"), InvalidArgument);
  EXPECT_THROW(OpenDevice("not a uri"), InvalidArgument);
  bool listed_openni2 = false;
  for (const BackendInfo& b : Backends()) listed_openni2 |= b.scheme == "openni2";
  EXPECT_TRUE(listed_openni2);
}

}  // namespace
}  // namespace stereorig
