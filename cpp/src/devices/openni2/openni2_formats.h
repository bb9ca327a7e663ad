#pragma once
// Translations between OpenNI2's sensor types / pixel formats / video modes and stereorig's.
#include <optional>
#include <vector>

#include <OniCAPI.h>

#include "stereorig/devices/device.h"

namespace stereorig::devices::openni2 {

OniSensorType ToOni(StreamType type);
std::optional<StreamType> FromOni(OniSensorType type);
// nullopt for formats stereorig does not know (OpenNI2's packed shift formats).
std::optional<PixelFormat> FromOni(OniPixelFormat format);
OniPixelFormat ToOni(PixelFormat format);

std::optional<VideoMode> FromOni(const OniVideoMode& mode);
OniVideoMode ToOni(const VideoMode& mode);
// The known modes of a sensor, in the driver's order, without duplicates.
std::vector<VideoMode> ModesOf(const OniSensorInfo& sensor);

}  // namespace stereorig::devices::openni2
