#include "devices/v4l2/v4l2_inputs.h"

#include <linux/videodev2.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <utility>

#include "devices/v4l2/v4l2_enumerate.h"
#include "devices/v4l2/v4l2_errno.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::v4l2 {
namespace {

// The names users know from capture-card tools (v4l2-ctl --set-standard), and their standard sets.
const std::pair<const char*, v4l2_std_id> kStandards[] = {
    {"NTSC", V4L2_STD_NTSC},   {"NTSC-JP", V4L2_STD_NTSC_M_JP}, {"PAL", V4L2_STD_PAL},     {"PAL-M", V4L2_STD_PAL_M},
    {"PAL-N", V4L2_STD_PAL_N}, {"PAL-60", V4L2_STD_PAL_60},     {"SECAM", V4L2_STD_SECAM},
};

}  // namespace

std::string InputList(int fd) {
  std::string list;
  v4l2_input input{};
  for (input.index = 0; Xioctl(fd, VIDIOC_ENUMINPUT, &input) == 0; ++input.index)
    list += (list.empty() ? "" : ", ") + std::to_string(input.index) + ": " + reinterpret_cast<const char*>(input.name);
  return list.empty() ? "none listed" : list;
}

void SelectInput(int fd, int index, const std::string& uri) {
  int value = index;
  if (Xioctl(fd, VIDIOC_S_INPUT, &value) != 0)
    throw DeviceError(uri + ": cannot select input " + std::to_string(index) + " (VIDIOC_S_INPUT: " + ErrnoText(errno) +
                      "); the node's inputs are " + InputList(fd));
}

void SelectStandard(int fd, const std::string& name, const std::string& uri) {
  std::string upper = name;
  std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char c) { return std::toupper(c); });
  const auto* found =
      std::find_if(std::begin(kStandards), std::end(kStandards), [&](const auto& s) { return upper == s.first; });
  if (found == std::end(kStandards)) {
    std::string names;
    for (const auto& s : kStandards) names += (names.empty() ? "" : ", ") + std::string(s.first);
    throw InvalidArgument("standard: expected one of " + names + ", got '" + name + "' (" + uri + ")");
  }
  v4l2_std_id id = found->second;
  if (Xioctl(fd, VIDIOC_S_STD, &id) != 0) {
    const int err = errno;
    throw DeviceError(uri + ": cannot select the " + found->first + " standard (VIDIOC_S_STD: " + ErrnoText(err) + ")" +
                      (err == ENODATA || err == ENOTTY ? ": this input has no analogue standards (a webcam or a "
                                                         "digital input); leave the standard option out"
                                                       : ""));
  }
}

}  // namespace stereorig::devices::v4l2
