#include "devices/freenect/freenect_device.h"

#include <sys/time.h>
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "devices/frames.h"
#include "devices/freenect/fakenect_dump.h"
#include "devices/options.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::freenect {
namespace {

// fakenect keeps its playback in process-wide statics: one fake device, one callback pair, and an INDEX.txt
// opened once (on the first freenect_process_events) and never rewound. So: one fakenect device open at a
// time, and one dump per process; reopening continues the playback where it stopped.
std::mutex g_fakenect_mutex;
bool g_fakenect_open = false;
std::string g_fakenect_playing;  // FAKENECT_PATH when the playback began; empty before

constexpr int kLibusbErrorInterrupted = -10;  // LIBUSB_ERROR_INTERRUPTED: a signal, not a device fault

bool IsNumber(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

struct ControlSpec {
  const char* name;
  double minimum, maximum, step, default_value;
  bool read_only;
  const char* description;
};
constexpr double kG = 9.80665;
const ControlSpec kControls[] = {
    {"tilt_angle", -27, 27, 0.5, 0, false,
     "tilt motor angle in degrees relative to the horizon (reads the accelerometer-measured angle; setting "
     "moves the motor, which takes about a second)"},
    {"led", 0, 6, 1, 1, false,
     "front LED: 0 off, 1 green, 2 red, 3 yellow, 4 blinking green, 5 blinking green (same as 4), "
     "6 blinking red/yellow; reads the last value set (NaN before: libfreenect cannot read it)"},
    {"accel_x", -4 * kG, 4 * kG, 0, 0, true, "accelerometer x in m/s^2 (raw counts / 819 * g)"},
    {"accel_y", -4 * kG, 4 * kG, 0, 0, true, "accelerometer y in m/s^2 (raw counts / 819 * g)"},
    {"accel_z", -4 * kG, 4 * kG, 0, 0, true, "accelerometer z in m/s^2 (raw counts / 819 * g)"},
    {"tilt_status", 0, 4, 1, 0, true, "tilt motor status: 0 stopped, 1 at its limit, 4 moving"},
};

const ControlSpec& FindControl(const std::string& name, const std::string& uri) {
  for (const ControlSpec& c : kControls)
    if (name == c.name) return c;
  std::string names;
  for (const ControlSpec& c : kControls) names += (names.empty() ? "" : ", ") + std::string(c.name);
  throw InvalidArgument("control: '" + name + "' is not a control of " + uri + "; expected one of " + names);
}

// freenect://<index> (empty: 0) or freenect://<camera serial>, as used in messages and DeviceInfo::uri.
std::string CanonicalUri(const Uri& uri) {
  if (uri.target.empty()) return "freenect://0";
  if (!IsNumber(uri.target)) return "freenect://" + uri.target;
  Require(uri.target.size() < 6, "uri", "a device index, got '" + uri.text + "'");
  return "freenect://" + std::to_string(std::atoi(uri.target.c_str()));
}

bool Matches(const VideoMode& m, const ModeRequest& r) {
  return (!r.width || m.width == r.width) && (!r.height || m.height == r.height) &&
         (r.fps <= 0 || std::abs(m.fps - r.fps) <= 1e-6 * r.fps) && (!r.format || m.format == *r.format);
}

}  // namespace

FreenectDevice::FreenectDevice(const Uri& uri, const DeviceOptions& options)
    : lib_(GetLibrary()), uri_(CanonicalUri(uri)), assembler_(uri_) {
  const std::string& target = uri.target;
  const bool by_serial = !target.empty() && !IsNumber(target);
  const int index = by_serial || target.empty() ? 0 : std::atoi(target.c_str());
  by_serial_ = by_serial;
  index_ = index;

  OptionReader reader(options, uri_);
  const std::string depth_format = reader.String("depth_format", "depth_1mm");
  Require(depth_format == "depth_1mm" || depth_format == "depth_raw11", "depth_format",
          "'depth_1mm' or 'depth_raw11', got '" + depth_format + "'");
  reader.RequireAllUsed();

  std::string name = "Kinect v1";
  if (lib_.is_fakenect) {
    if (by_serial || index != 0)
      throw DeviceError(uri_ + ": no device: fakenect replays a single Kinect, freenect://0");
    const FakenectDump dump = CheckFakenectDump(uri_);
    std::lock_guard<std::mutex> lock(g_fakenect_mutex);
    if (g_fakenect_open)
      throw DeviceError(uri_ + ": fakenect replays one device at a time and it is already open; close it first");
    if (!g_fakenect_playing.empty() && g_fakenect_playing != dump.path)
      throw DeviceError(uri_ + ": fakenect plays one dump per process: it is playing " + g_fakenect_playing +
                        ", FAKENECT_PATH is now " + dump.path + " (use a new process)");
    g_fakenect_open = true;
    owns_fakenect_ = true;
    name = "Kinect v1 (fakenect replay of " + dump.path + ")";
  }

  try {
    if (freenect_init(&ctx_, nullptr) < 0 || !ctx_) {
      ctx_ = nullptr;
      throw DeviceError(uri_ + ": no device: libfreenect cannot initialise libusb");
    }
    freenect_set_log_level(ctx_, FREENECT_LOG_FATAL);  // failures come back to the caller as DeviceError
    freenect_select_subdevices(ctx_,
                               static_cast<freenect_device_flags>(FREENECT_DEVICE_MOTOR | FREENECT_DEVICE_CAMERA));
    std::string serial;
    if (!lib_.is_fakenect) {
      const int count = freenect_num_devices(ctx_);
      if (count <= 0) throw DeviceError(uri_ + ": no device: libfreenect finds no Kinect");
      if (!by_serial && index >= count)
        throw DeviceError(uri_ + ": no device: no Kinect at index " + std::to_string(index) + " (" +
                          std::to_string(count) + " found)");
      if (lib_.list_device_attributes && lib_.free_device_attributes) {
        freenect_device_attributes* list = nullptr;
        if (lib_.list_device_attributes(ctx_, &list) >= 0) {
          int i = 0;
          for (freenect_device_attributes* a = list; a; a = a->next, ++i)
            if ((by_serial && a->camera_serial && target == a->camera_serial) || (!by_serial && i == index))
              serial = a->camera_serial ? a->camera_serial : "";
          lib_.free_device_attributes(list);
        }
      }
    }
    auto open = [&] {
      return by_serial ? freenect_open_device_by_camera_serial(ctx_, &dev_, target.c_str())
                       : freenect_open_device(ctx_, &dev_, index);
    };
    int opened = open();
    if ((opened < 0 || !dev_) && !lib_.is_fakenect) {
      // Some Kinects (model 1473 without its audio firmware) have no usable motor: stream without it; the
      // tilt controls then report the missing motor.
      dev_ = nullptr;
      freenect_select_subdevices(ctx_, FREENECT_DEVICE_CAMERA);
      opened = open();
    }
    if (opened < 0 || !dev_) {
      dev_ = nullptr;
      throw DeviceError(uri_ +
                        ": no device: cannot open the Kinect (unplugged, used by another process, or "
                        "no permission on its USB device?)");
    }
    if (by_serial) serial = target;
    freenect_set_user(dev_, this);
    freenect_set_depth_callback(dev_, &FreenectDevice::OnDepth);
    freenect_set_video_callback(dev_, &FreenectDevice::OnVideo);

    // The device's zero-plane parameters give its depth camera's focal length (freenect_camera_to_world
    // uses the same relation); fakenect has no registration data.
    if (!lib_.is_fakenect && lib_.copy_registration && lib_.destroy_registration) {
      freenect_registration reg = lib_.copy_registration(dev_);
      const double distance = reg.zero_plane_info.reference_distance;
      const double pixel = reg.zero_plane_info.reference_pixel_size;
      if (distance > 0 && pixel > 0) {
        const double f = distance / (2.0 * pixel);
        if (f > 300 && f < 1000) depth_focal_ = f;  // else keep the nominal value: the read went wrong
      }
      lib_.destroy_registration(&reg);
    }
    if (lib_.is_fakenect) fake_tilt_ = *freenect_get_tilt_state(dev_);  // the last record a replay applied

    modes_ = ListNativeModes();
    info_ = MakeDeviceInfo(uri_, serial, name, PixelFormatFromName(depth_format));
  } catch (...) {
    CloseLocked();
    throw;
  }
}

FreenectDevice::~FreenectDevice() { Close(); }

const NativeMode& FreenectDevice::FindNative(StreamType stream, const VideoMode& mode) const {
  for (const NativeMode& m : modes_)
    if (m.stream == stream && m.mode == mode) return m;
  throw DeviceError(uri_ + ": internal: no libfreenect mode for " + ToString(mode));
}

void FreenectDevice::Start(const StartOptions& options) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  if (!dev_) throw DeviceError(uri_ + ": the device is closed");
  if (streaming_) throw DeviceError(uri_ + ": already streaming; stop() before starting again");

  std::map<StreamType, ModeRequest> requests = options.streams;
  if (requests.empty()) requests = {{StreamType::kDepth, {}}, {StreamType::kColor, {}}};
  if (requests.count(StreamType::kColor) && requests.count(StreamType::kIr))
    throw DeviceError(uri_ +
                      ": libfreenect cannot stream color and ir at once (both use the Kinect's one "
                      "video stream); start one of them");

  ActiveStream depth, video;
  for (const auto& [type, request] : requests) {
    const StreamInfo* info = info_.Find(type);
    // The default mode when it fits the request (depth_format=...), else the first listed that does.
    const VideoMode chosen = info && Matches(info->default_mode, request)
                                 ? info->default_mode
                                 : SelectMode(info ? info->modes : std::vector<VideoMode>{}, request, uri_, type);
    ActiveStream& s = type == StreamType::kDepth ? depth : video;
    s.on = true;
    s.mode = FindNative(type, chosen);
  }

  bool registered = false;
  if (options.registration) {
    freenect_frame_mode reg_mode{};
    if (!HasRegisteredDepth(&reg_mode))
      throw DeviceError(uri_ + ": registration (FREENECT_DEPTH_REGISTERED) is not supported by " + lib_.description);
    if (!depth.on) throw DeviceError(uri_ + ": registration needs the depth stream");
    if (depth.mode.mode.format != PixelFormat::kDepth1mm)
      throw DeviceError(uri_ + ": registered depth comes only as depth_1mm (libfreenect converts it), not " +
                        std::string(PixelFormatName(depth.mode.mode.format)));
    depth.mode.native = reg_mode;
    depth.mode.convert_to_mm = false;
    registered = true;
  }
  if (options.mirror && !lib_.set_flag)
    throw DeviceError(uri_ + ": mirroring (freenect_set_flag) is not supported by " + lib_.description);
  // options.sync: the Kinect has no hardware frame sync; frame sets pair the latest depth and video frames.

  if (lib_.is_fakenect) {
    const FakenectDump dump = CheckFakenectDump(uri_);  // fakenect reads FAKENECT_PATH from now on
    std::lock_guard<std::mutex> fl(g_fakenect_mutex);
    if (!g_fakenect_playing.empty() && g_fakenect_playing != dump.path)
      throw DeviceError(uri_ + ": fakenect plays one dump per process: it is playing " + g_fakenect_playing +
                        ", FAKENECT_PATH is now " + dump.path + " (use a new process)");
    g_fakenect_playing = dump.path;
  }

  auto fail = [&](const char* what) { throw DeviceError(uri_ + ": libfreenect refused to " + what); };
  if (lib_.set_flag) {
    const freenect_flag_value v = options.mirror ? FREENECT_ON : FREENECT_OFF;
    if (depth.on && lib_.set_flag(dev_, FREENECT_MIRROR_DEPTH, v) < 0) fail("set depth mirroring");
    if (video.on && lib_.set_flag(dev_, FREENECT_MIRROR_VIDEO, v) < 0) fail("set video mirroring");
  }
  for (ActiveStream* s : {&depth, &video}) {
    if (!s->on) continue;
    const bool is_depth = s == &depth;
    if ((is_depth ? freenect_set_depth_mode(dev_, s->mode.native) : freenect_set_video_mode(dev_, s->mode.native)) < 0)
      fail(is_depth ? "set the depth mode" : "set the video mode");
    s->pool = BufferPool::Create(static_cast<std::size_t>(s->mode.native.bytes));
    s->buffer = s->pool->Take();
    if ((is_depth ? freenect_set_depth_buffer(dev_, s->buffer.get())
                  : freenect_set_video_buffer(dev_, s->buffer.get())) < 0)
      fail("take a frame buffer");
  }

  std::vector<StreamType> streams;
  if (depth.on) streams.push_back(StreamType::kDepth);
  if (video.on) streams.push_back(video.mode.stream);
  assembler_.Reset(streams, options.latest, options.queue_size);
  clock_.Reset();
  depth_ = std::move(depth);
  video_ = std::move(video);
  registered_ = registered;

  if (depth_.on && freenect_start_depth(dev_) < 0) fail("start the depth stream");
  if (video_.on && freenect_start_video(dev_) < 0) {
    if (depth_.on) freenect_stop_depth(dev_);
    fail("start the video stream");
  }
  stop_events_ = false;
  events_ = std::thread(&FreenectDevice::EventLoop, this);
  streaming_ = true;
}

void FreenectDevice::EventLoop() {
  while (!stop_events_.load()) {
    timeval timeout{0, 100000};
    int result = 0;
    try {
      result = freenect_process_events_timeout(ctx_, &timeout);
    } catch (const std::exception& e) {  // from Deliver (out of memory)
      assembler_.Fail(std::string("frame delivery failed: ") + e.what());
      return;
    }
    if (lib_.is_fakenect) {
      std::lock_guard<std::mutex> lock(control_mutex_);
      fake_tilt_ = *freenect_get_tilt_state(dev_);
    }
    if (result >= 0 || result == kLibusbErrorInterrupted) continue;
    if (lib_.is_fakenect) {
      assembler_.Finish();  // fakenect returns -1 once INDEX.txt is exhausted: the end of the recording
    } else {
      assembler_.Fail("device lost: libfreenect's event processing failed with libusb error " + std::to_string(result) +
                      " (unplugged?)");
    }
    return;
  }
}

void FreenectDevice::OnDepth(freenect_device* dev, void* data, std::uint32_t timestamp) {
  auto* self = static_cast<FreenectDevice*>(freenect_get_user(dev));
  if (self && self->depth_.on) self->Deliver(self->depth_, true, data, timestamp);
}

void FreenectDevice::OnVideo(freenect_device* dev, void* data, std::uint32_t timestamp) {
  auto* self = static_cast<FreenectDevice*>(freenect_get_user(dev));
  if (self && self->video_.on) self->Deliver(self->video_, false, data, timestamp);
}

// Runs on the event thread, inside freenect_process_events.
void FreenectDevice::Deliver(ActiveStream& s, bool depth, void* data, std::uint32_t timestamp) {
  const VideoMode& mode = s.mode.mode;
  Frame frame;
  if (s.mode.convert_to_mm) {
    std::uint8_t* pixels = nullptr;
    frame = AllocateFrame(s.mode.stream, mode.format, mode.width, mode.height, &pixels);
    mm_table_.Convert(static_cast<const std::uint16_t*>(data), reinterpret_cast<std::uint16_t*>(pixels),
                      static_cast<std::size_t>(mode.width) * static_cast<std::size_t>(mode.height));
    // The raw buffer stays with libfreenect for the next frame.
  } else if (data == s.buffer.get()) {
    frame.stream = s.mode.stream;
    frame.format = mode.format;
    frame.width = mode.width;
    frame.height = mode.height;
    frame.stride = static_cast<std::size_t>(mode.width) * static_cast<std::size_t>(BytesPerPixel(mode.format));
    frame.data = s.pool->Share(std::move(s.buffer));
    s.buffer = s.pool->Take();
    if (depth)
      freenect_set_depth_buffer(dev_, s.buffer.get());
    else
      freenect_set_video_buffer(dev_, s.buffer.get());
  } else {
    // The library delivered from a buffer of its own: copy (not expected with libfreenect or fakenect).
    std::uint8_t* pixels = nullptr;
    frame = AllocateFrame(s.mode.stream, mode.format, mode.width, mode.height, &pixels);
    std::memcpy(pixels, data, frame.stride * static_cast<std::size_t>(mode.height));
  }
  frame.timestamp = clock_.Seconds(timestamp);
  frame.host_time = MonotonicSeconds();
  frame.index = s.count++;
  assembler_.Push(std::move(frame));
}

void FreenectDevice::Stop() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  StopLocked();
}

void FreenectDevice::StopLocked() {
  if (!streaming_) return;
  stop_events_ = true;
  if (events_.joinable()) events_.join();  // fakenect: at most one recorded frame gap
  // Errors are ignored: after an unplug there is nothing left to stop.
  if (depth_.on) freenect_stop_depth(dev_);
  if (video_.on) freenect_stop_video(dev_);
  assembler_.Stop();
  streaming_ = false;
}

bool FreenectDevice::IsStreaming() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return streaming_;
}

std::map<StreamType, VideoMode> FreenectDevice::ActiveModes() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  std::map<StreamType, VideoMode> active;
  if (!streaming_) return active;
  if (depth_.on) active[StreamType::kDepth] = depth_.mode.mode;
  if (video_.on) active[video_.mode.stream] = video_.mode.mode;
  return active;
}

std::optional<FrameSet> FreenectDevice::Read(double timeout_s) {
  try {
    return assembler_.Pop(timeout_s);
  } catch (const DeviceError&) {
    // libfreenect notices an unplug only internally (its streams just stop), so a timeout on real hardware
    // looks at the bus: a Kinect that is gone is reported as such rather than as a timeout.
    if (!lib_.is_fakenect && !by_serial_) {
      std::lock_guard<std::mutex> lock(state_mutex_);
      if (ctx_ && streaming_ && freenect_num_devices(ctx_) <= index_)
        throw DeviceError(uri_ + ": device lost: the Kinect is no longer on the USB bus (unplugged?)");
    }
    throw;
  }
}

CameraModel FreenectDevice::Intrinsics(StreamType stream) const {
  const StreamInfo* info = info_.Find(stream);
  if (!info) throw DeviceError(uri_ + ": has no " + std::string(StreamName(stream)) + " stream");
  std::lock_guard<std::mutex> lock(state_mutex_);
  if (stream == StreamType::kDepth && streaming_ && registered_) {
    // Registered depth is warped to the 640x480 colour camera.
    return NominalIntrinsics(StreamType::kColor, VideoMode{640, 480, 30, PixelFormat::kRgb888}, depth_focal_);
  }
  VideoMode mode = info->default_mode;
  if (streaming_ && depth_.on && depth_.mode.stream == stream) mode = depth_.mode.mode;
  if (streaming_ && video_.on && video_.mode.stream == stream) mode = video_.mode.mode;
  return NominalIntrinsics(stream, mode, depth_focal_);
}

std::vector<ControlInfo> FreenectDevice::Controls() const {
  std::vector<ControlInfo> out;
  for (const ControlSpec& c : kControls)
    out.push_back({c.name, c.minimum, c.maximum, c.step, c.default_value, c.read_only, c.description});
  return out;
}

freenect_raw_tilt_state FreenectDevice::TiltState() const {
  std::lock_guard<std::mutex> lock(control_mutex_);
  if (!dev_) throw DeviceError(uri_ + ": the device is closed");
  if (lib_.is_fakenect) return fake_tilt_;  // the replay's latest `a` record
  if (freenect_update_tilt_state(dev_) < 0)
    throw DeviceError(uri_ + ": cannot read the tilt state (no motor subdevice?)");
  return *freenect_get_tilt_state(dev_);
}

double FreenectDevice::GetControl(const std::string& name) const {
  const ControlSpec& spec = FindControl(name, uri_);
  if (name == "led") {
    std::lock_guard<std::mutex> lock(control_mutex_);
    return led_;
  }
  freenect_raw_tilt_state state = TiltState();
  if (name == "tilt_angle") return freenect_get_tilt_degs(&state);
  if (name == "tilt_status") return static_cast<double>(freenect_get_tilt_status(&state));
  double xyz[3] = {0, 0, 0};
  freenect_get_mks_accel(&state, &xyz[0], &xyz[1], &xyz[2]);
  (void)spec;
  return name == "accel_x" ? xyz[0] : name == "accel_y" ? xyz[1] : xyz[2];
}

void FreenectDevice::SetControl(const std::string& name, double value) {
  const ControlSpec& spec = FindControl(name, uri_);
  if (spec.read_only) throw InvalidArgument("control: '" + name + "' of " + uri_ + " is read-only");
  Require(value >= spec.minimum && value <= spec.maximum, "value",
          name + " between " + std::to_string(spec.minimum) + " and " + std::to_string(spec.maximum) + ", got " +
              std::to_string(value));
  std::lock_guard<std::mutex> lock(control_mutex_);
  if (!dev_) throw DeviceError(uri_ + ": the device is closed");
  if (name == "tilt_angle") {
    if (freenect_set_tilt_degs(dev_, value) < 0) throw DeviceError(uri_ + ": cannot set the tilt angle");
    return;
  }
  Require(value == std::floor(value), "value", "an integer LED code 0..6, got " + std::to_string(value));
  if (freenect_set_led(dev_, static_cast<freenect_led_options>(static_cast<int>(value))) < 0)
    throw DeviceError(uri_ + ": cannot set the LED");
  led_ = value;
}

void FreenectDevice::Close() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  CloseLocked();
}

void FreenectDevice::CloseLocked() {
  StopLocked();
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    if (dev_) freenect_close_device(dev_);
    dev_ = nullptr;
  }
  if (ctx_) freenect_shutdown(ctx_);
  ctx_ = nullptr;
  depth_ = ActiveStream{};
  video_ = ActiveStream{};
  if (owns_fakenect_) {
    std::lock_guard<std::mutex> lock(g_fakenect_mutex);
    g_fakenect_open = false;
    owns_fakenect_ = false;
  }
}

}  // namespace stereorig::devices::freenect
