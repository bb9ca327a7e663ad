#pragma once
// libfreenect's frame modes as stereorig streams, the DeviceInfo of a Kinect, and its nominal intrinsics.
#include <string>
#include <vector>

#include <libfreenect.h>

#include "devices/freenect/freenect_library.h"
#include "stereorig/camera/camera_model.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices::freenect {

// One stereorig mode and the libfreenect mode that delivers it.
struct NativeMode {
  StreamType stream = StreamType::kDepth;
  VideoMode mode;
  freenect_frame_mode native{};
  bool convert_to_mm = false;  // depth_1mm computed from 11-bit codes (depth_conversion.h)
};

// What the running library offers, in stereorig's order (640x480 first). Depth: depth_1mm (libfreenect's
// FREENECT_DEPTH_MM when listed, which uses the device's registration parameters; else 11-bit codes converted
// by depth_conversion.h) and depth_raw11 (FREENECT_DEPTH_11BIT). Colour: FREENECT_VIDEO_RGB (640x480@30,
// 1280x1024@10). IR: FREENECT_VIDEO_IR_10BIT as gray16 and FREENECT_VIDEO_IR_8BIT as gray8 (640x488@30,
// 1280x1024@10). fakenect lists only 11-bit depth and 640x480 RGB, so under it there is no IR stream and
// depth_1mm is converted.
std::vector<NativeMode> ListNativeModes();
// Whether the library offers FREENECT_DEPTH_REGISTERED (depth in mm warped to the 640x480 colour camera).
bool HasRegisteredDepth(freenect_frame_mode* registered);

// The Kinect's DeviceInfo; `depth_default` (depth_1mm or depth_raw11) becomes the depth stream's default.
DeviceInfo MakeDeviceInfo(const std::string& uri, const std::string& serial, const std::string& name,
                          PixelFormat depth_default);

// Focal length of the depth/IR camera at 640 px width for a typical Kinect: the zero-plane parameters
// reference_distance = 120 mm and reference_pixel_size = 0.1042 mm (given for the 1280 px sensor, hence the
// factor 2) give f = 120 / (2 * 0.1042) = 575.8 px, the value ROS's openni/freenect drivers also use.
constexpr double kNominalDepthFocal = 120.0 / (2.0 * 0.1042);
// Colour camera focal length at 640 px width (ROS's default for the Kinect/PrimeSense RGB camera).
constexpr double kNominalColorFocal = 525.0;

// A pinhole for `stream` in `mode`: focal length scaled with the width from the 640 px value
// (`depth_focal` for depth and IR, kNominalColorFocal for colour), principal point at the image centre.
CameraModel NominalIntrinsics(StreamType stream, const VideoMode& mode, double depth_focal);

}  // namespace stereorig::devices::freenect
