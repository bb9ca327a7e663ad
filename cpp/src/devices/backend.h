#pragma once
// How a backend plugs into OpenDevice / ListDevices (registry.cpp). Each backend lives in its own folder and
// provides one factory, compiled only when its library was found (STEREORIG_HAVE_<BACKEND>).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "devices/uri.h"
#include "stereorig/devices/device.h"

namespace stereorig::devices {

struct Backend {
  std::string scheme;  // "openni2", "freenect", ...
  std::string detail;  // library and version, for `stereorig devices`
  // Devices present now; may be empty. Must not throw for "no device" (only for a broken driver stack).
  std::function<std::vector<DeviceInfo>()> list;
  // Opens a parsed URI of this scheme with merged options (URI query + caller's).
  std::function<std::unique_ptr<Device>(const Uri& uri, const DeviceOptions& options)> open;
};

#ifdef STEREORIG_HAVE_OPENNI2
Backend MakeOpenni2Backend();
#endif
#ifdef STEREORIG_HAVE_FREENECT
Backend MakeFreenectBackend();
#endif
#ifdef STEREORIG_HAVE_V4L2
Backend MakeV4l2Backend();
#endif
#ifdef STEREORIG_HAVE_PLAYBACK
Backend MakePlaybackBackend();
#endif
#ifdef STEREORIG_HAVE_RIG
Backend MakeStereoRigBackend();
#endif

}  // namespace stereorig::devices
