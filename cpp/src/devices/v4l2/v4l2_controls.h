#pragma once
// V4L2 controls as stereorig controls: every integer, boolean, menu, integer-menu, 64-bit integer and button
// control the driver lists (VIDIOC_QUERY_EXT_CTRL with V4L2_CTRL_FLAG_NEXT_CTRL), read and written with
// VIDIOC_G/S_EXT_CTRLS. The common camera controls get stable names (exposure, auto_exposure, gain, auto_gain,
// white_balance, auto_white_balance, focus, auto_focus, brightness, ...); the rest are the driver's names in
// snake case ("Test Pattern" -> test_pattern).
#include <cstdint>
#include <string>
#include <vector>

#include "stereorig/devices/device.h"

namespace stereorig::devices::v4l2 {

struct Control {
  ControlInfo info;
  std::uint32_t id = 0;
  std::uint32_t type = 0;
  std::uint32_t flags = 0;
};

std::vector<Control> EnumerateControls(int fd);
// Names the device's Controls in errors. Buttons have no value (InvalidArgument); writing one presses it.
double ReadControl(int fd, const Control& control, const std::string& uri);
void WriteControl(int fd, const Control& control, double value, const std::string& uri);
// "Test Pattern" -> "test_pattern"; "Exposure, Auto" -> "exposure_auto".
std::string SnakeCase(const std::string& name);

}  // namespace stereorig::devices::v4l2
