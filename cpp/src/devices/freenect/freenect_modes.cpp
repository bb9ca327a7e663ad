#include "devices/freenect/freenect_modes.h"

#include <algorithm>

namespace stereorig::devices::freenect {
namespace {

VideoMode ToVideoMode(const freenect_frame_mode& m, PixelFormat format) {
  return VideoMode{m.width, m.height, static_cast<double>(m.framerate), format};
}

// 640x480-class modes first: they are the defaults and what fakenect replays.
bool MediumFirst(const NativeMode& a, const NativeMode& b) {
  const bool am = a.native.resolution == FREENECT_RESOLUTION_MEDIUM;
  const bool bm = b.native.resolution == FREENECT_RESOLUTION_MEDIUM;
  return am && !bm;
}

}  // namespace

std::vector<NativeMode> ListNativeModes() {
  std::vector<NativeMode> depth_mm, depth_raw, color, ir16, ir8;
  const int depth_count = freenect_get_depth_mode_count();
  freenect_frame_mode raw11{};
  bool have_raw11 = false;
  for (int i = 0; i < depth_count; ++i) {
    const freenect_frame_mode m = freenect_get_depth_mode(i);
    if (!m.is_valid) continue;
    if (m.depth_format == FREENECT_DEPTH_11BIT) {
      depth_raw.push_back({StreamType::kDepth, ToVideoMode(m, PixelFormat::kDepthRaw11), m, false});
      raw11 = m;
      have_raw11 = true;
    } else if (m.depth_format == FREENECT_DEPTH_MM) {
      depth_mm.push_back({StreamType::kDepth, ToVideoMode(m, PixelFormat::kDepth1mm), m, false});
    }
  }
  if (depth_mm.empty() && have_raw11)
    depth_mm.push_back({StreamType::kDepth, ToVideoMode(raw11, PixelFormat::kDepth1mm), raw11, true});

  const int video_count = freenect_get_video_mode_count();
  for (int i = 0; i < video_count; ++i) {
    const freenect_frame_mode m = freenect_get_video_mode(i);
    if (!m.is_valid) continue;
    switch (m.video_format) {
      case FREENECT_VIDEO_RGB: color.push_back({StreamType::kColor, ToVideoMode(m, PixelFormat::kRgb888), m}); break;
      case FREENECT_VIDEO_IR_10BIT: ir16.push_back({StreamType::kIr, ToVideoMode(m, PixelFormat::kGray16), m}); break;
      case FREENECT_VIDEO_IR_8BIT: ir8.push_back({StreamType::kIr, ToVideoMode(m, PixelFormat::kGray8), m}); break;
      default: break;  // Bayer, YUV and packed IR: not stereorig formats
    }
  }
  std::vector<NativeMode> all;
  for (auto* group : {&depth_mm, &depth_raw, &color, &ir16, &ir8}) {
    std::stable_sort(group->begin(), group->end(), MediumFirst);
    all.insert(all.end(), group->begin(), group->end());
  }
  return all;
}

bool HasRegisteredDepth(freenect_frame_mode* registered) {
  const int count = freenect_get_depth_mode_count();
  for (int i = 0; i < count; ++i) {
    const freenect_frame_mode m = freenect_get_depth_mode(i);
    if (m.is_valid && m.depth_format == FREENECT_DEPTH_REGISTERED) {
      if (registered) *registered = m;
      return true;
    }
  }
  return false;
}

DeviceInfo MakeDeviceInfo(const std::string& uri, const std::string& serial, const std::string& name,
                          PixelFormat depth_default) {
  DeviceInfo info;
  info.uri = uri;
  info.backend = "freenect";
  info.name = name;
  info.vendor = "Microsoft";
  info.serial = serial;
  for (StreamType type : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
    StreamInfo s;
    s.type = type;
    for (const NativeMode& m : ListNativeModes())
      if (m.stream == type) s.modes.push_back(m.mode);
    if (s.modes.empty()) continue;
    s.default_mode = s.modes.front();
    if (type == StreamType::kDepth)
      for (const VideoMode& m : s.modes)
        if (m.format == depth_default) {
          s.default_mode = m;
          break;
        }
    info.streams.push_back(s);
  }
  return info;
}

CameraModel NominalIntrinsics(StreamType stream, const VideoMode& mode, double depth_focal) {
  const double scale = mode.width / 640.0;
  const double f = (stream == StreamType::kColor ? kNominalColorFocal : depth_focal) * scale;
  return CameraModel(ModelId::kPinhole, mode.width, mode.height,
                     {f, f, (mode.width - 1) / 2.0, (mode.height - 1) / 2.0});
}

}  // namespace stereorig::devices::freenect
