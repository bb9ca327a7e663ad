#pragma once
// errno as the V4L2 backend's messages show it: "Device or resource busy (errno 16)".
#include <cstring>
#include <string>

namespace stereorig::devices::v4l2 {

inline std::string ErrnoText(int err) {
  return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")";
}

}  // namespace stereorig::devices::v4l2
