// The OpenNI2 backend against the stereorig virtual camera (our OpenNI2 driver), loaded by Debian's
// libOpenNI2 from the private tree that ctest puts first on LD_LIBRARY_PATH. Pixels, indices, timestamps,
// modes and flags are checked exactly against the analytic scene (virtual_camera/scene.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"
#include "test_openni2_scene_check.h"
#include "virtual_camera/scene.h"

namespace stereorig {
namespace {

const char* kUri = "openni2://stereorig-vcam/0";

std::vector<VideoMode> Expected(StreamType type) {
  const auto m = [](int w, int h, int fps, PixelFormat f) { return VideoMode{w, h, double(fps), f}; };
  switch (type) {
    case StreamType::kDepth:
      return {m(640, 480, 30, PixelFormat::kDepth1mm), m(640, 480, 30, PixelFormat::kDepth100um),
              m(320, 240, 30, PixelFormat::kDepth1mm), m(320, 240, 30, PixelFormat::kDepth100um),
              m(320, 240, 60, PixelFormat::kDepth1mm)};
    case StreamType::kColor:
      return {m(640, 480, 30, PixelFormat::kRgb888), m(640, 480, 30, PixelFormat::kYuv422),
              m(320, 240, 30, PixelFormat::kRgb888), m(320, 240, 30, PixelFormat::kYuv422),
              m(320, 240, 60, PixelFormat::kRgb888)};
    case StreamType::kIr: return {m(640, 480, 30, PixelFormat::kGray16), m(320, 240, 30, PixelFormat::kGray16)};
  }
  return {};
}

double Timestamp(std::int64_t index, double fps) {
  return static_cast<double>(static_cast<std::uint64_t>(index) * vcam::PeriodMicroseconds(static_cast<int>(fps))) *
         1e-6;
}

StartOptions Only(StreamType type, const VideoMode& mode) {
  StartOptions o;
  o.streams[type] = ModeRequest{mode.width, mode.height, mode.fps, mode.format};
  return o;
}

PixelFormat Delivered(PixelFormat f) { return f == PixelFormat::kYuv422 ? PixelFormat::kRgb888 : f; }

TEST(Openni2VirtualCamera, ListFindsItWithEveryMode) {
  const std::vector<DeviceInfo> devices = ListDevices();
  const DeviceInfo* vcam = nullptr;
  for (const DeviceInfo& d : devices)
    if (d.uri == kUri) vcam = &d;
  ASSERT_NE(vcam, nullptr) << "the virtual camera is not enumerated";
  EXPECT_EQ(vcam->backend, "openni2");
  EXPECT_EQ(vcam->vendor, "stereorig");
  EXPECT_EQ(vcam->serial, "VCAM0001");
  for (StreamType t : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
    const StreamInfo* s = vcam->Find(t);
    ASSERT_NE(s, nullptr) << StreamName(t);
    EXPECT_EQ(s->modes, Expected(t)) << StreamName(t);
  }
}

TEST(Openni2VirtualCamera, FirstDeviceIsTheVirtualCameraWithDefaults) {
  std::unique_ptr<Device> d = OpenDevice("openni2://");
  EXPECT_EQ(d->Info().uri, kUri);
  for (StreamType t : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
    ASSERT_NE(d->Info().Find(t), nullptr);
    EXPECT_EQ(d->Info().Find(t)->default_mode, Expected(t).front());
  }
}

// Every mode of every stream: format, size, pixels, indices and timestamps of consecutive frames.
TEST(Openni2VirtualCamera, EveryModeDeliversTheScene) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  for (StreamType t : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
    for (const VideoMode& mode : Expected(t)) {
      SCOPED_TRACE(std::string(StreamName(t)) + " " + ToString(mode));
      d->Start(Only(t, mode));
      ASSERT_EQ(d->ActiveModes().at(t), mode);
      std::int64_t previous = -1;
      for (int i = 0; i < 2; ++i) {
        const std::optional<FrameSet> set = d->Read(2.0);
        ASSERT_TRUE(set.has_value());
        ASSERT_EQ(set->frames.size(), 1u);
        const Frame& f = set->frames[0];
        EXPECT_EQ(f.stream, t);
        EXPECT_EQ(f.format, Delivered(mode.format));
        ASSERT_EQ(f.width, mode.width);
        ASSERT_EQ(f.height, mode.height);
        EXPECT_EQ(f.timestamp, Timestamp(f.index, mode.fps));
        // OpenNI2 keeps only a few frames per stream: on a loaded machine the driver may skip one before our
        // pump reads it (a gap in the driver's index, never a repeat; the content check below uses f.index).
        if (previous >= 0) EXPECT_GT(f.index, previous);
        previous = f.index;
        EXPECT_EQ(test::CompareWithScene(f, test::Full(mode.width, mode.height), f.index, mode.format), "");
      }
      d->Stop();
    }
  }
}

// Depth and colour together: one set per device clock tick (identical indices), registration and sync
// requested after the streams start and read back from the driver.
TEST(Openni2VirtualCamera, DepthAndColorRegisteredAndSynchronized) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{320, 240, 30, PixelFormat::kDepth100um};
  o.streams[StreamType::kColor] = ModeRequest{320, 240, 30, PixelFormat::kYuv422};
  o.registration = true;
  o.sync = true;
  d->Start(o);
  EXPECT_EQ(d->GetControl("registration"), 1.0);
  EXPECT_EQ(d->GetControl("sync"), 1.0);
  for (int i = 0; i < 3; ++i) {
    const std::optional<FrameSet> set = d->Read(2.0);
    ASSERT_TRUE(set.has_value());
    EXPECT_EQ(set->index, i);
    const Frame* depth = set->Find(StreamType::kDepth);
    const Frame* color = set->Find(StreamType::kColor);
    ASSERT_TRUE(depth && color);
    EXPECT_EQ(depth->index, color->index);
    EXPECT_EQ(depth->timestamp, color->timestamp);
    EXPECT_EQ(test::CompareWithScene(*depth, test::Full(320, 240), depth->index, PixelFormat::kDepth100um), "");
    EXPECT_EQ(test::CompareWithScene(*color, test::Full(320, 240), color->index, PixelFormat::kYuv422), "");
  }
  d->Stop();
  StartOptions plain = o;
  plain.registration = false;
  plain.sync = false;
  d->Start(plain);
  EXPECT_EQ(d->GetControl("registration"), 0.0);
  EXPECT_EQ(d->GetControl("sync"), 0.0);
  EXPECT_THROW(d->SetControl("registration", 1), InvalidArgument);
  EXPECT_TRUE(d->Read(2.0).has_value());
}

TEST(Openni2VirtualCamera, MirroringInTheDriver) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{320, 240, 30, PixelFormat::kDepth1mm};
  o.streams[StreamType::kColor] = ModeRequest{320, 240, 30, PixelFormat::kRgb888};
  o.mirror = true;
  d->Start(o);
  const std::optional<FrameSet> set = d->Read(2.0);
  ASSERT_TRUE(set.has_value());
  const Frame& depth = *set->Find(StreamType::kDepth);
  const Frame& color = *set->Find(StreamType::kColor);
  EXPECT_EQ(test::CompareWithScene(depth, test::Full(320, 240, true), depth.index, PixelFormat::kDepth1mm), "");
  EXPECT_EQ(test::CompareWithScene(color, test::Full(320, 240, true), color.index, PixelFormat::kRgb888), "");
  // The shadow band (depth 0) is on the left of the scene, so on the right of a mirrored frame.
  EXPECT_EQ(reinterpret_cast<const std::uint16_t*>(depth.data.get())[319], 0);
}

TEST(Openni2VirtualCamera, CroppingWindowAndItsIntrinsics) {
  std::unique_ptr<Device> d = OpenDevice(std::string(kUri) + "?crop=100,50,200,120");
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{640, 480, 30, PixelFormat::kDepth1mm};
  o.streams[StreamType::kColor] = ModeRequest{640, 480, 30, PixelFormat::kYuv422};
  d->Start(o);
  const std::optional<FrameSet> set = d->Read(2.0);
  ASSERT_TRUE(set.has_value());
  for (const Frame& f : set->frames) {
    EXPECT_EQ(f.width, 200);
    EXPECT_EQ(f.height, 120);
    const PixelFormat mode = f.stream == StreamType::kDepth ? PixelFormat::kDepth1mm : PixelFormat::kYuv422;
    EXPECT_EQ(test::CompareWithScene(f, test::Window{640, 480, 100, 50, false}, f.index, mode), "");
  }
  const CameraModel k = d->Intrinsics(StreamType::kDepth);
  EXPECT_EQ(k.width(), 200);
  EXPECT_EQ(k.height(), 120);
  EXPECT_NEAR(k.cx(), 319.5 - 100, 1e-9);
  EXPECT_NEAR(k.cy(), 239.5 - 50, 1e-9);
  EXPECT_NEAR(k.fx(), 320.0 / std::tan(vcam::kDefaultHfov / 2), 1e-9);
}

TEST(Openni2VirtualCamera, IntrinsicsFromTheFieldOfView) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  for (StreamType t : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
    const CameraModel k = d->Intrinsics(t);  // default mode: 640x480
    EXPECT_EQ(k.model(), ModelId::kPinhole);
    EXPECT_EQ(k.width(), 640);
    EXPECT_EQ(k.height(), 480);
    const double hfov = vcam::kDefaultHfov, vfov = vcam::kDefaultVfov;
    EXPECT_NEAR(k.fx(), 320.0 / std::tan(hfov / 2), 1e-9);
    EXPECT_NEAR(k.fy(), 240.0 / std::tan(vfov / 2), 1e-9);
    EXPECT_DOUBLE_EQ(k.cx(), 319.5);
    EXPECT_DOUBLE_EQ(k.cy(), 239.5);
  }
  // The active mode's size.
  d->Start(Only(StreamType::kDepth, Expected(StreamType::kDepth)[2]));
  const CameraModel k = d->Intrinsics(StreamType::kDepth);
  EXPECT_EQ(k.width(), 320);
  EXPECT_DOUBLE_EQ(k.cx(), 159.5);
  // A consistency check of the FOV convention: the pixel these intrinsics project the sphere's centre C
  // to looks along the ray through C, which meets the sphere at |C| - r, i.e. at depth zc (1 - r / |C|).
  const std::optional<FrameSet> set = d->Read(2.0);
  ASSERT_TRUE(set.has_value());
  const Frame& f = set->frames[0];
  const double xc = -300.0 + 4.0 * static_cast<double>(f.index % 150), yc = 100.0, zc = 1500.0;
  const int u = static_cast<int>(std::lround(k.fx() * xc / zc + k.cx()));
  const int v = static_cast<int>(std::lround(k.fy() * yc / zc + k.cy()));
  const std::uint16_t z = reinterpret_cast<const std::uint16_t*>(f.data.get() + v * f.stride)[u];
  const double norm = std::sqrt(xc * xc + yc * yc + zc * zc);
  EXPECT_NEAR(z, zc * (1.0 - vcam::kSphereRadius / norm), 1.5);  // 1 mm steps, pixel rounding
}

TEST(Openni2VirtualCamera, UnsupportedModeIsADeviceErrorListingTheModes) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{1280, 1024, 0, std::nullopt};
  try {
    d->Start(o);
    FAIL() << "no error";
  } catch (const DeviceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(kUri), std::string::npos) << what;
    EXPECT_NE(what.find("640x480@30 depth_1mm"), std::string::npos) << what;
  }
  EXPECT_FALSE(d->IsStreaming());
  // Still usable.
  d->Start(Only(StreamType::kDepth, Expected(StreamType::kDepth)[2]));
  EXPECT_TRUE(d->Read(2.0).has_value());
}

TEST(Openni2VirtualCamera, BadOptionsAreInvalidArguments) {
  EXPECT_THROW(OpenDevice(std::string(kUri) + "?speed=2"), InvalidArgument);  // playback only
  EXPECT_THROW(OpenDevice(std::string(kUri) + "?crop=1,2,3"), InvalidArgument);
  EXPECT_THROW(OpenDevice("openni2://no-such-device"), DeviceError);
}

TEST(Openni2VirtualCamera, StalledCameraTimesOut) {
  setenv("STEREORIG_VCAM_STALL_AFTER", "2", 1);
  std::unique_ptr<Device> d = OpenDevice(kUri);
  unsetenv("STEREORIG_VCAM_STALL_AFTER");
  d->Start(Only(StreamType::kDepth, Expected(StreamType::kDepth)[2]));
  EXPECT_TRUE(d->Read(2.0).has_value());
  EXPECT_TRUE(d->Read(2.0).has_value());
  try {
    d->Read(0.15);
    FAIL() << "no timeout";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("timeout"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(kUri), std::string::npos) << e.what();
  }
  d->Close();
  std::unique_ptr<Device> again = OpenDevice(kUri);
  again->Start(Only(StreamType::kDepth, Expected(StreamType::kDepth)[2]));
  EXPECT_TRUE(again->Read(2.0).has_value());
}

TEST(Openni2VirtualCamera, UnplugMidStreamThrowsAndTheDeviceReopens) {
  setenv("STEREORIG_VCAM_UNPLUG_AFTER", "4", 1);
  std::unique_ptr<Device> d = OpenDevice(kUri);
  unsetenv("STEREORIG_VCAM_UNPLUG_AFTER");
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{320, 240, 30, PixelFormat::kDepth1mm};
  o.streams[StreamType::kColor] = ModeRequest{320, 240, 30, PixelFormat::kRgb888};
  d->Start(o);
  int sets = 0;
  try {
    for (; sets < 10; ++sets) d->Read(2.0);
    FAIL() << "no error after the unplug";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("disconnected"), std::string::npos) << e.what();
  }
  EXPECT_LE(sets, 2);                       // 4 frames = 2 sets at most
  EXPECT_THROW(d->Read(0.1), DeviceError);  // stays failed
  d->Stop();
  EXPECT_THROW(d->Start(o), DeviceError);
  d->Close();
  // The process is fine and the camera comes back.
  std::unique_ptr<Device> again = OpenDevice(kUri);
  again->Start(o);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(again->Read(2.0).has_value());
}

TEST(Openni2VirtualCamera, ReadAfterStopThrowsAndTheDeviceRestartsAndReopens) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  EXPECT_THROW(d->Read(0.1), DeviceError);  // not started
  const StartOptions o = Only(StreamType::kIr, Expected(StreamType::kIr)[1]);
  d->Start(o);
  EXPECT_THROW(d->Start(o), InvalidArgument);
  const std::optional<FrameSet> first = d->Read(2.0);
  ASSERT_TRUE(first.has_value());
  d->Stop();
  d->Stop();  // idempotent
  EXPECT_FALSE(d->IsStreaming());
  EXPECT_THROW(d->Read(0.1), DeviceError);
  // A frame handed out before Stop stays valid (it holds the driver's buffer).
  EXPECT_EQ(
      test::CompareWithScene(first->frames[0], test::Full(320, 240), first->frames[0].index, PixelFormat::kGray16), "");
  d->Start(o);
  const std::optional<FrameSet> again = d->Read(2.0);
  ASSERT_TRUE(again.has_value());
  EXPECT_GT(again->frames[0].index, first->frames[0].index);
  d->Close();
  d->Close();
  EXPECT_THROW(d->Read(0.1), DeviceError);
  std::unique_ptr<Device> reopened = OpenDevice(kUri);
  reopened->Start(o);
  EXPECT_TRUE(reopened->Read(2.0).has_value());
}

TEST(Openni2VirtualCamera, ColorCameraControls) {
  std::unique_ptr<Device> d = OpenDevice(kUri);
  std::vector<std::string> names;
  for (const ControlInfo& c : d->Controls()) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"registration", "sync", "auto_exposure", "auto_white_balance", "exposure",
                                             "gain"}));
  EXPECT_EQ(d->GetControl("auto_exposure"), 1.0);  // the virtual camera's defaults
  EXPECT_EQ(d->GetControl("exposure"), 100.0);
  d->SetControl("auto_exposure", 0);
  d->SetControl("exposure", 250);
  d->SetControl("gain", 7);
  EXPECT_EQ(d->GetControl("auto_exposure"), 0.0);
  EXPECT_EQ(d->GetControl("exposure"), 250.0);
  EXPECT_EQ(d->GetControl("gain"), 7.0);
  EXPECT_THROW(d->SetControl("exposure", -1), InvalidArgument);
  EXPECT_THROW(d->SetControl("auto_exposure", 2), InvalidArgument);
  EXPECT_THROW(d->GetControl("tilt"), InvalidArgument);
}

// Frames outlive their device and OpenNI2 itself (the last frame shuts OpenNI2 down).
TEST(Openni2VirtualCamera, FramesOutliveTheDevice) {
  Frame kept;
  {
    std::unique_ptr<Device> d = OpenDevice(kUri);
    d->Start(Only(StreamType::kDepth, Expected(StreamType::kDepth)[0]));
    std::optional<FrameSet> set = d->Read(2.0);
    ASSERT_TRUE(set.has_value());
    kept = set->frames[0];
  }
  EXPECT_EQ(test::CompareWithScene(kept, test::Full(640, 480), kept.index, PixelFormat::kDepth1mm), "");
}

}  // namespace
}  // namespace stereorig
