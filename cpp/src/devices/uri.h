#pragma once
// Device URIs: "<scheme>://<target>[?key=value&key=value]". The target is backend-specific: empty (first
// device), a device id, a number, or an absolute path ("openni2:///data/x.oni" has target "/data/x.oni").
#include <string>

#include "stereorig/devices/device.h"

namespace stereorig::devices {

struct Uri {
  std::string text;     // as given, for error messages
  std::string scheme;   // lower case
  std::string target;   // percent-decoded
  DeviceOptions query;  // percent-decoded keys and values
};

// Throws InvalidArgument("uri: ...") when there is no "scheme://".
Uri ParseUri(const std::string& text);

}  // namespace stereorig::devices
