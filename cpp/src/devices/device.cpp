// Names, mode selection and the defaults of the Device interface.
#include "stereorig/devices/device.h"

#include <chrono>
#include <cstdio>
#include <sstream>

#include "stereorig/core/error.h"

namespace stereorig {
namespace {

struct FormatName {
  PixelFormat format;
  const char* name;
  int bytes;
};
constexpr FormatName kFormats[] = {
    {PixelFormat::kDepth1mm, "depth_1mm", 2},
    {PixelFormat::kDepth100um, "depth_100um", 2},
    {PixelFormat::kDepthRaw11, "depth_raw11", 2},
    {PixelFormat::kRgb888, "rgb888", 3},
    {PixelFormat::kYuv422, "yuv422", 2},
    {PixelFormat::kYuyv, "yuyv", 2},
    {PixelFormat::kGray8, "gray8", 1},
    {PixelFormat::kGray16, "gray16", 2},
    {PixelFormat::kJpeg, "jpeg", 0},
    {PixelFormat::kBayerGrbg, "bayer_grbg", 1},
    {PixelFormat::kBayerRggb, "bayer_rggb", 1},
    {PixelFormat::kBayerBggr, "bayer_bggr", 1},
    {PixelFormat::kBayerGbrg, "bayer_gbrg", 1},
};

std::string FormatList() {
  std::string s;
  for (const auto& f : kFormats) s += (s.empty() ? "" : ", ") + std::string(f.name);
  return s;
}

}  // namespace

const char* StreamName(StreamType stream) {
  switch (stream) {
    case StreamType::kDepth: return "depth";
    case StreamType::kColor: return "color";
    case StreamType::kIr: return "ir";
  }
  return "?";
}

StreamType StreamFromName(const std::string& name) {
  if (name == "depth") return StreamType::kDepth;
  if (name == "color" || name == "colour" || name == "rgb") return StreamType::kColor;
  if (name == "ir") return StreamType::kIr;
  throw InvalidArgument("stream: expected 'depth', 'color' or 'ir', got '" + name + "'");
}

const char* PixelFormatName(PixelFormat format) {
  for (const auto& f : kFormats)
    if (f.format == format) return f.name;
  return "?";
}

PixelFormat PixelFormatFromName(const std::string& name) {
  for (const auto& f : kFormats)
    if (name == f.name) return f.format;
  throw InvalidArgument("format: expected one of " + FormatList() + ", got '" + name + "'");
}

int BytesPerPixel(PixelFormat format) {
  for (const auto& f : kFormats)
    if (f.format == format) return f.bytes;
  return 0;
}

std::string ToString(const VideoMode& mode) {
  char fps[32];
  std::snprintf(fps, sizeof fps, "%g", mode.fps);
  return std::to_string(mode.width) + "x" + std::to_string(mode.height) + "@" + fps + " " +
         PixelFormatName(mode.format);
}

bool FrameRateMatches(double offered, double requested) {
  return requested <= 0 || std::abs(offered - requested) <= 5e-3 * requested;
}

VideoMode SelectMode(const std::vector<VideoMode>& modes, const ModeRequest& request, const std::string& uri,
                     StreamType stream) {
  const VideoMode* best = nullptr;
  for (const VideoMode& m : modes) {
    if (request.width && m.width != request.width) continue;
    if (request.height && m.height != request.height) continue;
    if (!FrameRateMatches(m.fps, request.fps)) continue;
    if (request.format && m.format != *request.format) continue;
    if (!best) best = &m;
    if (request.fps <= 0) break;  // the first listed one
    if (std::abs(m.fps - request.fps) < std::abs(best->fps - request.fps)) best = &m;
  }
  if (best) return *best;
  std::ostringstream os;
  os << uri << ": unsupported " << StreamName(stream) << " mode ";
  os << (request.width ? std::to_string(request.width) : "*") << "x"
     << (request.height ? std::to_string(request.height) : "*") << "@";
  if (request.fps > 0)
    os << request.fps;
  else
    os << "*";
  os << " " << (request.format ? PixelFormatName(*request.format) : "*") << "; the device offers ";
  if (modes.empty()) os << "no " << StreamName(stream) << " stream";
  for (std::size_t i = 0; i < modes.size(); ++i) os << (i ? ", " : "") << ToString(modes[i]);
  throw DeviceError(os.str());
}

const StreamInfo* DeviceInfo::Find(StreamType type) const {
  for (const StreamInfo& s : streams)
    if (s.type == type) return &s;
  return nullptr;
}

cv::Mat Frame::Mat() const {
  int type = CV_8UC1;
  switch (format) {
    case PixelFormat::kDepth1mm:
    case PixelFormat::kDepth100um:
    case PixelFormat::kDepthRaw11:
    case PixelFormat::kGray16: type = CV_16UC1; break;
    case PixelFormat::kRgb888: type = CV_8UC3; break;
    case PixelFormat::kYuv422:
    case PixelFormat::kYuyv: type = CV_8UC2; break;
    case PixelFormat::kJpeg:
      return cv::Mat(1, static_cast<int>(stride), CV_8UC1, const_cast<std::uint8_t*>(data.get()));
    default: type = CV_8UC1; break;
  }
  if (!data) return cv::Mat();
  return cv::Mat(height, width, type, const_cast<std::uint8_t*>(data.get()), stride);
}

const Frame* FrameSet::Find(StreamType type) const {
  for (const Frame& f : frames)
    if (f.stream == type) return &f;
  return nullptr;
}

const Frame* FrameSet::Find(StreamType type, int sensor) const {
  for (const Frame& f : frames)
    if (f.stream == type && f.sensor == sensor) return &f;
  return nullptr;
}

double Device::GetControl(const std::string& name) const {
  throw InvalidArgument("control: '" + name + "' is not a control of " + Info().uri + " (it has none)");
}

void Device::SetControl(const std::string& name, double) {
  throw InvalidArgument("control: '" + name + "' is not a control of " + Info().uri + " (it has none)");
}

void Device::StartRecording(const std::string&) {
  throw InvalidArgument("record: the " + Info().backend +
                        " backend has no native recording; use stereorig.DirectoryRecorder");
}

void Device::StopRecording() {}

double MonotonicSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace stereorig
