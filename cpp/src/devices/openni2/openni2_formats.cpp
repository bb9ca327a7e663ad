#include "devices/openni2/openni2_formats.h"

#include <algorithm>

#include "stereorig/core/error.h"

namespace stereorig::devices::openni2 {

OniSensorType ToOni(StreamType type) {
  switch (type) {
    case StreamType::kDepth: return ONI_SENSOR_DEPTH;
    case StreamType::kColor: return ONI_SENSOR_COLOR;
    case StreamType::kIr: return ONI_SENSOR_IR;
  }
  return ONI_SENSOR_DEPTH;
}

std::optional<StreamType> FromOni(OniSensorType type) {
  switch (type) {
    case ONI_SENSOR_DEPTH: return StreamType::kDepth;
    case ONI_SENSOR_COLOR: return StreamType::kColor;
    case ONI_SENSOR_IR: return StreamType::kIr;
    default: return std::nullopt;
  }
}

std::optional<PixelFormat> FromOni(OniPixelFormat format) {
  switch (format) {
    case ONI_PIXEL_FORMAT_DEPTH_1_MM: return PixelFormat::kDepth1mm;
    case ONI_PIXEL_FORMAT_DEPTH_100_UM: return PixelFormat::kDepth100um;
    case ONI_PIXEL_FORMAT_RGB888: return PixelFormat::kRgb888;
    case ONI_PIXEL_FORMAT_YUV422: return PixelFormat::kYuv422;
    case ONI_PIXEL_FORMAT_YUYV: return PixelFormat::kYuyv;
    case ONI_PIXEL_FORMAT_GRAY8: return PixelFormat::kGray8;
    case ONI_PIXEL_FORMAT_GRAY16: return PixelFormat::kGray16;
    case ONI_PIXEL_FORMAT_JPEG: return PixelFormat::kJpeg;
    default: return std::nullopt;
  }
}

OniPixelFormat ToOni(PixelFormat format) {
  switch (format) {
    case PixelFormat::kDepth1mm: return ONI_PIXEL_FORMAT_DEPTH_1_MM;
    case PixelFormat::kDepth100um: return ONI_PIXEL_FORMAT_DEPTH_100_UM;
    case PixelFormat::kRgb888: return ONI_PIXEL_FORMAT_RGB888;
    case PixelFormat::kYuv422: return ONI_PIXEL_FORMAT_YUV422;
    case PixelFormat::kYuyv: return ONI_PIXEL_FORMAT_YUYV;
    case PixelFormat::kGray8: return ONI_PIXEL_FORMAT_GRAY8;
    case PixelFormat::kGray16: return ONI_PIXEL_FORMAT_GRAY16;
    case PixelFormat::kJpeg: return ONI_PIXEL_FORMAT_JPEG;
    default: break;
  }
  throw InvalidArgument(std::string("format: OpenNI2 has no pixel format ") + PixelFormatName(format));
}

std::optional<VideoMode> FromOni(const OniVideoMode& mode) {
  const std::optional<PixelFormat> format = FromOni(mode.pixelFormat);
  if (!format) return std::nullopt;
  VideoMode m;
  m.width = mode.resolutionX;
  m.height = mode.resolutionY;
  m.fps = mode.fps;
  m.format = *format;
  return m;
}

OniVideoMode ToOni(const VideoMode& mode) {
  OniVideoMode m;
  m.pixelFormat = ToOni(mode.format);
  m.resolutionX = mode.width;
  m.resolutionY = mode.height;
  m.fps = static_cast<int>(mode.fps + 0.5);
  return m;
}

std::vector<VideoMode> ModesOf(const OniSensorInfo& sensor) {
  std::vector<VideoMode> modes;
  for (int i = 0; i < sensor.numSupportedVideoModes; ++i) {
    const std::optional<VideoMode> m = FromOni(sensor.pSupportedVideoModes[i]);
    if (m && std::find(modes.begin(), modes.end(), *m) == modes.end()) modes.push_back(*m);
  }
  return modes;
}

}  // namespace stereorig::devices::openni2
