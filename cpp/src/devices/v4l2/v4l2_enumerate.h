#pragma once
// What a V4L2 node is and offers: VIDIOC_QUERYCAP, then every decodable pixel format (VIDIOC_ENUM_FMT), its
// frame sizes (VIDIOC_ENUM_FRAMESIZES) and frame intervals (VIDIOC_ENUM_FRAMEINTERVALS) as modes.
#include <cstdint>
#include <string>
#include <vector>

#include "devices/v4l2/v4l2_decode.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices::v4l2 {

// ioctl retried on EINTR; returns its result (-1 with errno set on failure).
int Xioctl(int fd, unsigned long request, void* arg);

struct Capabilities {
  std::string driver, card, bus_info;
  std::uint32_t version = 0;
  std::uint32_t device_caps = 0;  // of this node (V4L2_CAP_DEVICE_CAPS), else the device's capabilities
  bool capture = false;           // single-planar video capture with streaming I/O: what this backend reads
};
// False when fd is not a V4L2 node.
bool QueryCapabilities(int fd, Capabilities* caps);

struct NativeMode {
  VideoMode mode;  // width, height, fps (0: the driver lists no frame rate), ModeFormat(native)
  NativeFormat native = NativeFormat::kYuyv;
  std::uint32_t fourcc = 0;
  std::uint32_t interval_num = 0, interval_den = 0;  // timeperframe for VIDIOC_S_PARM; 0/0 when unknown
  bool listed = true;  // false for a BGR24 mode whose RGB24 twin lists as the same rgb888 VideoMode
};
// Every mode of every decodable format, in the driver's order of formats and sizes, each size's frame rates
// fastest first. Stepwise / continuous size and interval ranges contribute their ends and the
// common sizes (320x240, 640x480, 1280x720, ...) and rates (60, 30, 25, 15) inside them. A BGR24 mode that
// duplicates an RGB24 one (both list as rgb888) is marked unlisted; format=BGR3 still selects it.
std::vector<NativeMode> EnumerateModes(int fd);
// Also the non-decodable formats' fourccs, for error messages.
std::vector<std::string> UndecodableFormats(int fd);

// 640x480 YUYV, else 640x480 in any format, else the first listed mode; modes must hold a listed one.
const NativeMode& DefaultMode(const std::vector<NativeMode>& modes);

// "/dev/video0", "/dev/video1", ... present now, in numeric order.
std::vector<std::string> VideoNodes();

// One colour stream, or one ir stream for a sensor whose every format is grey (GREY / Y16): see README.md.
DeviceInfo MakeDeviceInfo(const std::string& uri, const Capabilities& caps, const std::vector<NativeMode>& modes,
                          const NativeMode& default_mode);
StreamType StreamOf(const std::vector<NativeMode>& modes);

}  // namespace stereorig::devices::v4l2
