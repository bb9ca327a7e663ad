// The v4l2:// scheme: Linux video-capture nodes (UVC webcams, gspca's Kinect colour and IR, vivid).
#include <fcntl.h>
#include <linux/version.h>
#include <unistd.h>
#include <memory>

#include "devices/backend.h"
#include "devices/v4l2/v4l2_device.h"
#include "devices/v4l2/v4l2_enumerate.h"

namespace stereorig::devices {
namespace {

std::vector<DeviceInfo> ListNodes() {
  std::vector<DeviceInfo> found;
  for (const std::string& node : v4l2::VideoNodes()) {
    const int fd = ::open(node.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;  // busy or no permission: not listed
    v4l2::Capabilities caps;
    if (v4l2::QueryCapabilities(fd, &caps) && caps.capture) {
      const std::vector<v4l2::NativeMode> modes = v4l2::EnumerateModes(fd);
      if (!modes.empty())
        found.push_back(v4l2::MakeDeviceInfo("v4l2://" + node, caps, modes, v4l2::DefaultMode(modes)));
    }
    ::close(fd);
  }
  return found;
}

}  // namespace

Backend MakeV4l2Backend() {
  Backend b;
  b.scheme = "v4l2";
  b.detail = "Linux V4L2 (headers " + std::to_string(LINUX_VERSION_CODE >> 16) + "." +
             std::to_string((LINUX_VERSION_CODE >> 8) & 0xff) + "), mmap streaming";
  b.list = &ListNodes;
  b.open = [](const Uri& uri, const DeviceOptions& options) -> std::unique_ptr<Device> {
    return std::make_unique<v4l2::V4l2Device>(uri, options);
  };
  return b;
}

}  // namespace stereorig::devices
