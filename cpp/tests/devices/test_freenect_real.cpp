// The freenect:// backend against the real libfreenect (no fakenect). Without a Kinect this checks that the
// backend says "no device" cleanly; with one plugged in it checks that it streams and reopens, so users with
// a Kinect v1 can verify their setup with plain ctest.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"

namespace stereorig {
namespace {

std::vector<DeviceInfo> Kinects() {
  std::vector<DeviceInfo> out;
  for (const DeviceInfo& d : ListDevices())
    if (d.backend == "freenect") out.push_back(d);
  return out;
}

TEST(FreenectReal, RunsAgainstTheRealLibrary) {
  bool found = false;
  for (const BackendInfo& b : Backends())
    if (b.scheme == "freenect") {
      found = true;
      EXPECT_TRUE(b.available);
      EXPECT_EQ(b.detail.find("fakenect"), std::string::npos) << b.detail;
      EXPECT_NE(b.detail.find("libfreenect"), std::string::npos) << b.detail;
    }
  EXPECT_TRUE(found);
}

TEST(FreenectReal, ListAndOpenAgree) {
  const std::vector<DeviceInfo> kinects = Kinects();
  const std::string beyond = "freenect://" + std::to_string(kinects.size());
  try {
    OpenDevice(beyond);
    ADD_FAILURE() << beyond << " opened although only " << kinects.size() << " Kinects are listed";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find(beyond + ": no device"), std::string::npos) << e.what();
  }
  if (kinects.empty()) return;               // nothing more to check without hardware: the refusal above is the test
  for (int round = 0; round < 2; ++round) {  // the second round checks reopening
    auto device = OpenDevice(kinects[0].uri);
    device->Start(StartOptions{});
    std::optional<FrameSet> set = device->Read(5.0);
    ASSERT_TRUE(set);
    const Frame* depth = set->Find(StreamType::kDepth);
    const Frame* color = set->Find(StreamType::kColor);
    ASSERT_TRUE(depth && color);
    EXPECT_EQ(depth->format, PixelFormat::kDepth1mm);
    EXPECT_EQ(depth->width, 640);
    EXPECT_EQ(color->format, PixelFormat::kRgb888);
    EXPECT_GT(depth->timestamp, 0.0);
    // The 60 MHz tick rate: over 10 more sets, device-clock and host-clock intervals agree.
    std::optional<FrameSet> last;
    for (int i = 0; i < 10; ++i) last = device->Read(5.0);
    ASSERT_TRUE(last);
    const double device_s = last->Find(StreamType::kDepth)->timestamp - depth->timestamp;
    const double host_s = last->Find(StreamType::kDepth)->host_time - depth->host_time;
    EXPECT_NEAR(device_s / host_s, 1.0, 0.1) << device_s << " s of device clock in " << host_s << " s";
    const double gravity =
        std::hypot(device->GetControl("accel_x"), device->GetControl("accel_y"), device->GetControl("accel_z"));
    EXPECT_NEAR(gravity, 9.81, 2.0);  // a Kinect at rest measures gravity
    device->Close();
  }
}

}  // namespace
}  // namespace stereorig
