// The "openni2" scheme: openni2:// (first device), openni2://<OpenNI2 device URI> (e.g. openni2://Dummy,
// openni2://1d27/0601@2/5, openni2://stereorig-vcam/0), openni2:///path/file.oni (playback).
// Options: crop=X,Y,W,H (every started stream, where the driver crops); playback only: speed=<float>
// (1 = real time, <= 0 = as fast as the reader takes frames, without drops), loop=<bool>,
// start_frame=<N> (skip frames with an index below N: OpenNI2's own seek crashes, upstream bug #51, so
// seeking is "open again with start_frame").
#include <cstdio>
#include <sstream>

#include "devices/backend.h"
#include "devices/openni2/openni2_device.h"
#include "devices/openni2/openni2_formats.h"
#include "devices/openni2/openni2_runtime.h"
#include "devices/openni2/openni2_thread.h"
#include "devices/options.h"
#include "stereorig/core/error.h"

namespace stereorig::devices {
namespace {

using openni2::Crop;
using openni2::OpenOptions;

Crop ParseCrop(const std::string& text, const std::string& uri) {
  Crop c;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &c.x, &c.y, &c.width, &c.height, &tail) != 4 || c.x < 0 || c.y < 0 ||
      c.width <= 0 || c.height <= 0)
    throw InvalidArgument("crop: " + uri + ": expected X,Y,WIDTH,HEIGHT (non-negative origin, positive size), got '" +
                          text + "'");
  return c;
}

std::vector<DeviceInfo> ListOpenni2() {
  std::shared_ptr<openni2::Runtime> runtime;
  try {
    runtime = openni2::Runtime::Acquire("openni2://");
  } catch (const DeviceError&) {
    return {};  // no usable driver: no device
  }
  return openni2::OniThread::Get().Call([] {
    OniDeviceInfo* list = nullptr;
    int count = 0;
    std::vector<DeviceInfo> out;
    if (oniGetDeviceList(&list, &count) != ONI_STATUS_OK) return out;
    for (int i = 0; i < count; ++i) {
      const std::string uri = list[i].uri;
      if (uri.size() > 4 && uri.compare(uri.size() - 4, 4, ".oni") == 0) continue;  // recordings being played
      DeviceInfo d;
      d.uri = std::string("openni2://") + list[i].uri;
      d.backend = "openni2";
      d.name = list[i].name;
      d.vendor = list[i].vendor;
      // The modes need the device open for a moment (it may be busy in another process: then none).
      OniDeviceHandle h = nullptr;
      if (oniDeviceOpen(list[i].uri, &h) == ONI_STATUS_OK) {
        for (StreamType type : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
          const OniSensorInfo* sensor = oniDeviceGetSensorInfo(h, openni2::ToOni(type));
          if (sensor == nullptr) continue;
          StreamInfo s;
          s.type = type;
          s.modes = openni2::ModesOf(*sensor);
          if (s.modes.empty()) continue;
          s.default_mode = s.modes.front();
          d.streams.push_back(s);
        }
        char serial[ONI_MAX_STR] = {0};
        int size = sizeof serial;
        if (oniDeviceGetProperty(h, ONI_DEVICE_PROPERTY_SERIAL_NUMBER, serial, &size) == ONI_STATUS_OK)
          d.serial.assign(serial, strnlen(serial, sizeof serial));
        oniDeviceClose(h);
      }
      out.push_back(std::move(d));
    }
    oniReleaseDeviceList(list);
    return out;
  });
}

std::unique_ptr<Device> OpenOpenni2(const Uri& uri, const DeviceOptions& options) {
  const std::string name = "openni2://" + uri.target;
  OptionReader reader(options, name);
  OpenOptions o;
  o.oni_uri = uri.target;
  o.playback = !o.oni_uri.empty() && o.oni_uri.front() == '/';
  if (o.playback) {
    o.speed = reader.Double("speed", 1.0);
    o.loop = reader.Bool("loop", false);
    o.start_frame = reader.Int("start_frame", 0);
    Require(o.start_frame >= 0, "start_frame", "a frame index >= 0");
  }
  if (reader.Has("crop")) o.crop = ParseCrop(reader.String("crop", ""), name);
  reader.RequireAllUsed();
  return std::make_unique<openni2::Openni2Device>(name, o);
}

}  // namespace

Backend MakeOpenni2Backend() {
  Backend b;
  b.scheme = "openni2";
  const OniVersion v = openni2::OniThread::Get().Call([] { return oniGetVersion(); });  // needs no initialization
  std::ostringstream detail;
  detail << "OpenNI2 " << v.major << "." << v.minor << "." << v.maintenance << "." << v.build;
  b.detail = detail.str();
  b.list = ListOpenni2;
  b.open = OpenOpenni2;
  return b;
}

}  // namespace stereorig::devices
