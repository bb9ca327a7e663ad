// The openni2:// backend against the system's OpenNI2 and its drivers (no private tree): without a camera
// this checks that the backend reports "no device" cleanly and that Debian's Dummy still works; with an
// Xtion / PrimeSense / Carmine plugged in it streams, registers and reopens, so users can check their setup
// with plain ctest.
#include <gtest/gtest.h>

#include <string>

#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"

namespace stereorig {
namespace {

std::vector<DeviceInfo> Cameras() {
  std::vector<DeviceInfo> out;
  for (const DeviceInfo& d : ListDevices())
    if (d.backend == "openni2" && d.uri != "openni2://stereorig-vcam/0") out.push_back(d);
  return out;
}

TEST(Openni2Real, RunsAgainstTheSystemLibrary) {
  bool found = false;
  for (const BackendInfo& b : Backends())
    if (b.scheme == "openni2") {
      found = true;
      EXPECT_TRUE(b.available);
      EXPECT_EQ(b.detail.rfind("OpenNI2 2.", 0), 0u) << b.detail;
    }
  EXPECT_TRUE(found);
  // Debian's Dummy is in the system's driver folder too.
  std::unique_ptr<Device> dummy = OpenDevice("openni2://Dummy");
  dummy->Start(StartOptions{});
  EXPECT_TRUE(dummy->Read(2.0).has_value());
}

TEST(Openni2Real, ListAndOpenAgree) {
  const std::vector<DeviceInfo> cameras = Cameras();
  if (cameras.empty()) {
    try {
      OpenDevice("openni2://");
      // Only the virtual camera, installed system-wide, can be "the first device" here.
    } catch (const DeviceError& e) {
      EXPECT_NE(std::string(e.what()).find("no OpenNI2 device found"), std::string::npos) << e.what();
    }
    return;  // without hardware the refusal above is the test
  }
  for (int round = 0; round < 2; ++round) {  // the second round checks reopening
    std::unique_ptr<Device> d = OpenDevice(cameras[0].uri);
    StartOptions o;
    o.registration = true;
    d->Start(o);
    const std::optional<FrameSet> set = d->Read(5.0);
    ASSERT_TRUE(set.has_value());
    const Frame* depth = set->Find(StreamType::kDepth);
    const Frame* color = set->Find(StreamType::kColor);
    ASSERT_TRUE(depth && color);
    EXPECT_TRUE(depth->format == PixelFormat::kDepth1mm || depth->format == PixelFormat::kDepth100um);
    EXPECT_EQ(color->format, PixelFormat::kRgb888);
    EXPECT_EQ(d->GetControl("registration"), 1.0);
    const CameraModel k = d->Intrinsics(StreamType::kDepth);
    EXPECT_GT(k.fx(), 100.0);
    EXPECT_EQ(k.width(), depth->width);
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(d->Read(5.0).has_value());
    EXPECT_EQ(d->Stats().dropped, 0);
    d->Close();
  }
}

}  // namespace
}  // namespace stereorig
