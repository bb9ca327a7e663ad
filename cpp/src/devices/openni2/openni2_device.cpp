#include "devices/openni2/openni2_device.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>
#include <thread>
#include <utility>

#include "devices/color_convert.h"
#include "devices/frames.h"
#include "devices/openni2/openni2_formats.h"
#include "devices/openni2/openni2_thread.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::openni2 {
namespace {

constexpr StreamType kAllStreams[] = {StreamType::kDepth, StreamType::kColor, StreamType::kIr};
// Debian's DummyDevice starts a thread per stream that sets its own "running" flag when it first runs and
// sleeps 33 ms per frame; stop() only clears the flag and nothing joins the thread. Stopping before the
// thread ran is lost, and destroying the stream (or unloading the driver) while it sleeps crashes.
constexpr auto kDummyMinRun = std::chrono::milliseconds(100);
constexpr auto kDummyDrain = std::chrono::milliseconds(150);

// OpenNI2's speed for "as fast as the reader takes frames": manual mode (a frame per request).
constexpr float kManualSpeed = -1.0f;

// OpenNI2 shares one device per URI: a recording opened twice would be one player read by two devices.
// Each open of a file already open gets its own spelling of the path ("/./tmp/x.oni"), hence its own
// player. Only touched on the OpenNI2 thread.
std::set<std::string>& OpenRecordings() {
  static std::set<std::string> open;
  return open;
}

template <typename T>
OniStatus GetStreamProperty(OniStreamHandle s, int id, T* value) {
  int size = sizeof(T);
  return oniStreamGetProperty(s, id, value, &size);
}
template <typename T>
OniStatus SetStreamProperty(OniStreamHandle s, int id, const T& value) {
  return oniStreamSetProperty(s, id, &value, sizeof(T));
}

void MirrorRows(std::uint8_t* pixels, std::size_t stride, int width, int height, int bpp) {
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = pixels + static_cast<std::size_t>(y) * stride;
    for (int a = 0, b = width - 1; a < b; ++a, --b) std::swap_ranges(row + a * bpp, row + (a + 1) * bpp, row + b * bpp);
  }
}

// Camera controls of the colour stream that OpenNI2 names, where the driver supports them.
struct ControlDef {
  const char* name;
  int property;
  double minimum, maximum;
  bool boolean;
  const char* description;
};
constexpr ControlDef kColorControls[] = {
    {"auto_exposure", ONI_STREAM_PROPERTY_AUTO_EXPOSURE, 0, 1, true, "colour auto exposure on (1) / off (0)"},
    {"auto_white_balance", ONI_STREAM_PROPERTY_AUTO_WHITE_BALANCE, 0, 1, true, "colour auto white balance"},
    {"exposure", ONI_STREAM_PROPERTY_EXPOSURE, 0, 65535, false, "colour exposure (driver units)"},
    {"gain", ONI_STREAM_PROPERTY_GAIN, 0, 65535, false, "colour gain (driver units)"},
};

}  // namespace

Openni2Device::Openni2Device(std::string uri, OpenOptions options)
    : uri_(std::move(uri)), options_(std::move(options)), assembler_(uri_) {
  runtime_ = Runtime::Acquire(uri_);  // not on the OpenNI2 thread (it waits for it)
  OniThread::Get().Call([&] { Open(); });
}

void Openni2Device::Open() {
  if (options_.playback) {
    struct stat st;
    if (::stat(options_.oni_uri.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
      throw DeviceError(uri_ + ": no such recording '" + options_.oni_uri + "'");
  }
  std::string spelled = options_.oni_uri;
  if (options_.playback) {
    while (OpenRecordings().count(spelled)) spelled = "/." + spelled;
  }
  const char* target = spelled.empty() ? nullptr : spelled.c_str();
  if (target == nullptr) {
    OniDeviceInfo* list = nullptr;
    int count = 0;
    if (oniGetDeviceList(&list, &count) == ONI_STATUS_OK) oniReleaseDeviceList(list);
    if (count == 0)
      throw DeviceError(uri_ +
                        ": no OpenNI2 device found (plugged in? readable by this user? Debian's udev "
                        "rules give access to the plugdev group)");
  }
  const OniStatus rc = oniDeviceOpen(target, &device_);
  if (rc != ONI_STATUS_OK) {
    device_ = nullptr;
    if (options_.playback)
      throw DeviceError(uri_ +
                        ": not a readable OpenNI2 recording (cut, damaged, or not an .oni file): " + OniError(rc));
    throw DeviceError(uri_ + ": cannot open the device: " + OniError(rc));
  }
  try {
    OniDeviceInfo oi;
    std::memset(&oi, 0, sizeof oi);
    oniDeviceGetInfo(device_, &oi);
    oni_uri_ = oi.uri;  // what OpenNI2's events name
    info_.uri = "openni2://" + (options_.playback ? options_.oni_uri : oni_uri_);
    if (options_.playback) OpenRecordings().insert(oni_uri_);
    info_.backend = "openni2";
    info_.name = oi.name;
    info_.vendor = oi.vendor;
    char serial[ONI_MAX_STR] = {0};
    int size = sizeof serial;
    if (oniDeviceGetProperty(device_, ONI_DEVICE_PROPERTY_SERIAL_NUMBER, serial, &size) == ONI_STATUS_OK)
      info_.serial.assign(serial, strnlen(serial, sizeof serial));
    dummy_quirks_ = info_.vendor == "Table Tennis";  // how Debian's DummyDevice introduces itself
    if (options_.playback) {
      const float speed =
          options_.speed <= 0 || options_.start_frame > 0 ? kManualSpeed : static_cast<float>(options_.speed);
      const OniBool repeat = options_.loop ? TRUE : FALSE;
      if (oniDeviceSetProperty(device_, ONI_DEVICE_PROPERTY_PLAYBACK_SPEED, &speed, sizeof speed) != ONI_STATUS_OK ||
          oniDeviceSetProperty(device_, ONI_DEVICE_PROPERTY_PLAYBACK_REPEAT_ENABLED, &repeat, sizeof repeat) !=
              ONI_STATUS_OK)
        throw DeviceError(uri_ +
                          ": the playback driver refused the speed / loop settings: " + OniError(ONI_STATUS_ERROR));
    }
    CreateStreams();
    if (streams_.empty()) throw DeviceError(uri_ + ": the device has no depth, colour or IR stream");
  } catch (...) {
    for (Stream& s : streams_) oniStreamDestroy(s.handle);
    streams_.clear();
    oniDeviceClose(device_);
    device_ = nullptr;
    if (options_.playback && !oni_uri_.empty()) OpenRecordings().erase(oni_uri_);
    throw;
  }
  runtime_->Watch(oni_uri_, this);
}

Openni2Device::~Openni2Device() {
  try {
    Close();
  } catch (...) {
  }
}

void Openni2Device::CreateStreams() {
  for (StreamType type : kAllStreams) {
    const OniSensorInfo* sensor = oniDeviceGetSensorInfo(device_, ToOni(type));
    if (sensor == nullptr) continue;
    Stream s;
    s.type = type;
    const OniStatus rc = oniDeviceCreateStream(device_, ToOni(type), &s.handle);
    if (rc != ONI_STATUS_OK)
      throw DeviceError(uri_ + ": cannot create the " + StreamName(type) + " stream: " + OniError(rc));
    StreamInfo info;
    info.type = type;
    info.modes = ModesOf(*sensor);
    OniVideoMode current;
    std::optional<VideoMode> current_mode;
    if (GetStreamProperty(s.handle, ONI_STREAM_PROPERTY_VIDEO_MODE, &current) == ONI_STATUS_OK)
      current_mode = FromOni(current);
    if (current_mode && std::find(info.modes.begin(), info.modes.end(), *current_mode) == info.modes.end())
      info.modes.insert(info.modes.begin(), *current_mode);
    if (info.modes.empty()) {  // only formats stereorig does not know
      oniStreamDestroy(s.handle);
      continue;
    }
    info.default_mode = current_mode ? *current_mode : info.modes.front();
    s.mode = info.default_mode;
    streams_.push_back(s);
    info_.streams.push_back(info);
  }
}

Openni2Device::Stream* Openni2Device::Find(StreamType type) {
  for (Stream& s : streams_)
    if (s.type == type) return &s;
  return nullptr;
}
const Openni2Device::Stream* Openni2Device::Find(StreamType type) const {
  for (const Stream& s : streams_)
    if (s.type == type) return &s;
  return nullptr;
}

void Openni2Device::Fail(const std::string& what, OniStatus status) const {
  throw DeviceError(uri_ + ": " + what + ": " + OniError(status));
}

void Openni2Device::Start(const StartOptions& options) {
  OniThread::Get().Call([&] { StartOnThread(options); });
}

void Openni2Device::StartOnThread(const StartOptions& options) {
  std::lock_guard<std::mutex> lock(control_);
  if (closed_) throw DeviceError(uri_ + ": the device is closed");
  if (unplugged_) throw DeviceError(uri_ + ": the device was disconnected; close it and open it again");
  if (streaming_) throw InvalidArgument("start: " + uri_ + " is already streaming; stop() it first");

  // No streams named: depth and colour, or whatever the device has. IR only on request: PrimeSense
  // sensors cannot stream colour and IR at the same time.
  std::map<StreamType, ModeRequest> requests = options.streams;
  if (requests.empty()) {
    for (const Stream& s : streams_)
      if (s.type != StreamType::kIr || !Find(StreamType::kColor)) requests[s.type] = ModeRequest{};
  }
  for (const auto& [type, request] : requests) {
    if (Find(type) == nullptr) {
      std::string have;
      for (const Stream& s : streams_) have += std::string(have.empty() ? "" : ", ") + StreamName(s.type);
      throw DeviceError(uri_ + ": the device has no " + StreamName(type) + " stream (it has " + have + ")");
    }
  }

  for (Stream& s : streams_) s.selected = false;
  std::vector<StreamType> types;
  for (StreamType type : kAllStreams) {
    auto it = requests.find(type);
    if (it == requests.end()) continue;
    Stream& s = *Find(type);
    const VideoMode mode = SelectMode(info_.Find(type)->modes, it->second, uri_, type);
    if (!options_.playback) {
      OniVideoMode current;
      const bool same = GetStreamProperty(s.handle, ONI_STREAM_PROPERTY_VIDEO_MODE, &current) == ONI_STATUS_OK &&
                        FromOni(current) == std::optional<VideoMode>(mode);
      if (!same) {
        const OniStatus rc = SetStreamProperty(s.handle, ONI_STREAM_PROPERTY_VIDEO_MODE, ToOni(mode));
        if (rc != ONI_STATUS_OK)
          Fail(std::string("cannot set the ") + StreamName(type) + " mode " + ToString(mode), rc);
      }
    }
    // Mirroring in the driver where it can (PS1080, the virtual camera); a recording or Debian's Dummy
    // cannot, so the rows are flipped while the frame is copied.
    s.software_mirror = false;
    if (!options_.playback && oniStreamIsPropertySupported(s.handle, ONI_STREAM_PROPERTY_MIRRORING)) {
      const OniBool on = options.mirror ? TRUE : FALSE;
      if (SetStreamProperty(s.handle, ONI_STREAM_PROPERTY_MIRRORING, on) != ONI_STATUS_OK)
        s.software_mirror = options.mirror;
    } else {
      s.software_mirror = options.mirror;
    }
    const bool can_crop = !options_.playback && oniStreamIsPropertySupported(s.handle, ONI_STREAM_PROPERTY_CROPPING);
    if (options_.crop) {
      if (!can_crop) throw DeviceError(uri_ + ": the " + std::string(StreamName(type)) + " stream cannot crop");
      const OniCropping c{TRUE, options_.crop->x, options_.crop->y, options_.crop->width, options_.crop->height};
      const OniStatus rc = SetStreamProperty(s.handle, ONI_STREAM_PROPERTY_CROPPING, c);
      if (rc != ONI_STATUS_OK)
        Fail(std::string("cannot crop the ") + StreamName(type) + " stream (" + ToString(mode) + ") to " +
                 std::to_string(c.width) + "x" + std::to_string(c.height) + "+" + std::to_string(c.originX) + "+" +
                 std::to_string(c.originY),
             rc);
    } else if (can_crop) {
      const OniCropping off{FALSE, 0, 0, 0, 0};
      SetStreamProperty(s.handle, ONI_STREAM_PROPERTY_CROPPING, off);
    }
    s.mode = mode;
    s.selected = true;
    types.push_back(type);
  }

  if (options.registration &&
      !oniDeviceIsImageRegistrationModeSupported(device_, ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR))
    throw DeviceError(uri_ + ": the driver does not support depth-to-colour registration");

  start_options_ = options;
  assembler_.Reset(types, options.latest, options.queue_size);
  end_of_file_ = false;
  sets_read_ = 0;
  try {
    StartStreamsLocked();
  } catch (...) {
    StopStreamsLocked();
    assembler_.Stop();
    throw;
  }
  streaming_ = true;
  // The OpenNI2 thread now waits on these streams between calls.
  pump_streams_.clear();
  pump_handles_.clear();
  for (const Stream& s : streams_)
    if (s.selected) {
      pump_streams_.push_back(s);
      pump_handles_.push_back(s.handle);
    }
  manual_ = options_.playback && (options_.speed <= 0 || options_.start_frame > 0);
  skipping_ = options_.playback && options_.start_frame > 0;
  pump_done_ = false;
  last_index_.clear();
  reached_.clear();
  pumping_ = true;
  OniThread::Get().AddSource(this);
}

// Starts the selected streams, then what OpenNI2 wants set on running streams: registration and sync.
void Openni2Device::StartStreamsLocked() {
  started_at_ = std::chrono::steady_clock::now();
  for (Stream& s : streams_) {
    if (!s.selected || s.started) continue;
    const OniStatus rc = oniStreamStart(s.handle);
    if (rc != ONI_STATUS_OK)
      Fail(std::string("cannot start the ") + StreamName(s.type) + " stream " + ToString(s.mode), rc);
    s.started = true;
  }
  ApplyRegistrationLocked();
  if (start_options_.sync) {
    const OniStatus rc = oniDeviceEnableDepthColorSync(device_);
    if (rc != ONI_STATUS_OK) Fail("cannot enable depth/colour frame sync", rc);
  }
}

void Openni2Device::ApplyRegistrationLocked() {
  const OniImageRegistrationMode mode =
      start_options_.registration ? ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR : ONI_IMAGE_REGISTRATION_OFF;
  if (!start_options_.registration && !oniDeviceIsPropertySupported(device_, ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION))
    return;  // nothing to switch off
  const OniStatus rc = oniDeviceSetProperty(device_, ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION, &mode, sizeof mode);
  if (rc != ONI_STATUS_OK && start_options_.registration) Fail("cannot enable depth-to-colour registration", rc);
}

void Openni2Device::StopStreamsLocked() {
  if (start_options_.sync) oniDeviceDisableDepthColorSync(device_);
  bool any = false;
  for (const Stream& s : streams_) any = any || s.started;
  if (!any) return;
  if (dummy_quirks_) std::this_thread::sleep_until(started_at_ + kDummyMinRun);
  for (Stream& s : streams_) {
    if (!s.started) continue;
    oniStreamStop(s.handle);
    s.started = false;
  }
  if (dummy_quirks_) std::this_thread::sleep_for(kDummyDrain);
}

void Openni2Device::DestroyRecorderLocked() {
  if (recorder_ == nullptr) return;
  oniRecorderStop(recorder_);
  oniRecorderDestroy(&recorder_);  // writes the file's tables and closes it
  recorder_ = nullptr;
  if (std::unique_ptr<AtomicFile> file = std::move(recording_file_)) {
    try {
      file->Commit();
    } catch (const DeviceError& e) {
      recording_error_ = e.what();
    }
  }
}

void Openni2Device::RaiseRecordingErrorLocked() {
  if (recording_error_.empty()) return;
  const std::string message = std::move(recording_error_);
  recording_error_.clear();
  throw DeviceError(message);
}

void Openni2Device::Stop() {
  OniThread::Get().Call([&] {
    std::lock_guard<std::mutex> lock(control_);
    StopLocked();
    RaiseRecordingErrorLocked();
  });
}

void Openni2Device::StopLocked() {
  if (!streaming_) return;
  assembler_.Stop();  // wakes a waiting Read: it throws "not streaming"
  OniThread::Get().RemoveSource(this);
  pumping_ = false;
  StopStreamsLocked();
  // Only now, with no driver thread delivering frames: OpenNI2's recorder can deadlock otherwise.
  DestroyRecorderLocked();
  for (Stream& s : streams_) s.selected = false;
  streaming_ = false;
}

bool Openni2Device::IsStreaming() const {
  std::lock_guard<std::mutex> lock(control_);
  return streaming_;
}

std::map<StreamType, VideoMode> Openni2Device::ActiveModes() const {
  std::lock_guard<std::mutex> lock(control_);
  std::map<StreamType, VideoMode> modes;
  if (!streaming_) return modes;
  for (const Stream& s : streams_)
    if (s.selected) modes[s.type] = s.mode;
  return modes;
}

std::optional<FrameSet> Openni2Device::Read(double timeout_s) {
  std::optional<FrameSet> set = assembler_.Pop(timeout_s);
  if (set) {
    ++sets_read_;
    if (options_.playback) OniThread::Get().Wake();  // fast playback may wait for room in the queue
  }
  return set;
}

void Openni2Device::Streams(std::vector<OniStreamHandle>* out) {
  if (!pumping_ || pump_done_ || unplugged_) return;
  // Fast playback produces a frame only when waited for: wait only while the queue has room (no drops).
  if (manual_ && !skipping_ && !start_options_.latest) {
    const std::int64_t queued = assembler_.Stats().frame_sets - sets_read_.load();
    if (queued >= static_cast<std::int64_t>(std::max<std::size_t>(1, start_options_.queue_size))) return;
  }
  for (std::size_t i = 0; i < pump_streams_.size(); ++i)
    if (Find(pump_streams_[i].type)->started) out->push_back(pump_handles_[i]);
}

void Openni2Device::OnRound() {
  // The player reports the end of a recording before its last frame was taken: drain, then finish.
  if (!pumping_ || pump_done_ || !end_of_file_) return;
  int index = -1;
  if (oniWaitForAnyStream(pump_handles_.data(), static_cast<int>(pump_handles_.size()), &index, 0) == ONI_STATUS_OK &&
      index >= 0) {
    OniFrame* frame = nullptr;
    if (oniStreamReadFrame(pump_handles_[index], &frame) == ONI_STATUS_OK && frame != nullptr) {
      OnFrame(static_cast<std::size_t>(index), frame);
      return;
    }
  }
  assembler_.Finish();
  pump_done_ = true;
}

void Openni2Device::OnError(OniStatus status) {
  if (pump_done_) return;
  assembler_.Fail("OpenNI2 stopped delivering frames: " + OniError(status));
  pump_done_ = true;
}

void Openni2Device::Abandon() {
  std::lock_guard<std::mutex> lock(control_);
  assembler_.Stop();
  pumping_ = false;
  StopStreamsLocked();
  DestroyRecorderLocked();
}

void Openni2Device::OnFrame(std::size_t index, OniFrame* frame) {
  const Stream& stream = pump_streams_.at(index);
  if (skipping_) {
    auto last = last_index_.find(stream.type);
    const bool wrapped = last != last_index_.end() && frame->frameIndex < last->second;
    last_index_[stream.type] = frame->frameIndex;
    if (wrapped) {
      oniFrameRelease(frame);
      assembler_.Fail("start_frame=" + std::to_string(options_.start_frame) + " is beyond the recording's last " +
                      StreamName(stream.type) + " frame");
      pump_done_ = true;
      return;
    }
    if (frame->frameIndex < options_.start_frame) {
      oniFrameRelease(frame);
      return;
    }
    reached_[stream.type] = true;
    if (reached_.size() == pump_streams_.size()) {
      skipping_ = false;
      if (options_.speed > 0) {  // back to the requested pace
        manual_ = false;
        const float speed = static_cast<float>(options_.speed);
        oniDeviceSetProperty(device_, ONI_DEVICE_PROPERTY_PLAYBACK_SPEED, &speed, sizeof speed);
      }
    }
  }
  try {
    assembler_.Push(MakeFrame(frame, stream));
  } catch (const std::exception& e) {
    assembler_.Fail(e.what());
    pump_done_ = true;
  }
}

Frame Openni2Device::MakeFrame(OniFrame* frame, const Stream& stream) {
  const std::optional<PixelFormat> format = FromOni(frame->videoMode.pixelFormat);
  if (!format) {
    const int code = frame->videoMode.pixelFormat;
    oniFrameRelease(frame);
    throw DeviceError(uri_ + ": the driver delivered pixel format " + std::to_string(code) + ", unknown to stereorig");
  }
  Frame out;
  const bool yuv = *format == PixelFormat::kYuv422 || *format == PixelFormat::kYuyv;
  if (yuv || stream.software_mirror) {
    // A copy: 4:2:2 becomes RGB, or the rows are flipped. The driver's frame goes back at once.
    const PixelFormat delivered = yuv ? PixelFormat::kRgb888 : *format;
    std::uint8_t* pixels = nullptr;
    try {
      out = AllocateFrame(stream.type, delivered, frame->width, frame->height, &pixels);
    } catch (...) {
      oniFrameRelease(frame);
      throw;
    }
    const auto* src = static_cast<const std::uint8_t*>(frame->data);
    if (*format == PixelFormat::kYuv422) {
      UyvyToRgb(src, frame->stride, frame->width, frame->height, pixels, out.stride);
    } else if (*format == PixelFormat::kYuyv) {
      YuyvToRgb(src, frame->stride, frame->width, frame->height, pixels, out.stride);
    } else {
      for (int y = 0; y < frame->height; ++y)
        std::memcpy(pixels + y * out.stride, src + static_cast<std::size_t>(y) * frame->stride, out.stride);
    }
    if (stream.software_mirror) MirrorRows(pixels, out.stride, out.width, out.height, BytesPerPixel(delivered));
  } else {
    // Zero copy: the pixels stay in OpenNI2's frame; the last holder releases our reference (and with it,
    // possibly, OpenNI2 itself: the deleter keeps the runtime alive).
    out.stream = stream.type;
    out.format = *format;
    out.width = frame->width;
    out.height = frame->height;
    out.stride = static_cast<std::size_t>(frame->stride);
    std::shared_ptr<Runtime> runtime = runtime_;
    out.data = std::shared_ptr<const std::uint8_t>(
        static_cast<const std::uint8_t*>(frame->data), [runtime, frame](const std::uint8_t*) {
          // Released on the OpenNI2 thread, whichever thread drops the last reference (openni2_thread.h).
          OniThread::Get().Post([runtime, frame] { oniFrameRelease(frame); });
        });
  }
  out.timestamp = static_cast<double>(frame->timestamp) * 1e-6;
  out.host_time = MonotonicSeconds();
  out.index = frame->frameIndex;
  if (yuv || stream.software_mirror) oniFrameRelease(frame);
  return out;
}

CameraModel Openni2Device::Intrinsics(StreamType type) const {
  return OniThread::Get().Call([&]() -> CameraModel {
    std::lock_guard<std::mutex> lock(control_);
    if (closed_) throw DeviceError(uri_ + ": the device is closed");
    const Stream* s = Find(type);
    if (s == nullptr) throw InvalidArgument(std::string("stream: ") + uri_ + " has no " + StreamName(type) + " stream");
    // Registered depth is in the colour camera's geometry: its field of view applies.
    const Stream* fov_of = s;
    if (type == StreamType::kDepth && streaming_ && start_options_.registration && Find(StreamType::kColor))
      fov_of = Find(StreamType::kColor);
    float hfov = 0, vfov = 0;
    if (GetStreamProperty(fov_of->handle, ONI_STREAM_PROPERTY_HORIZONTAL_FOV, &hfov) != ONI_STATUS_OK ||
        GetStreamProperty(fov_of->handle, ONI_STREAM_PROPERTY_VERTICAL_FOV, &vfov) != ONI_STATUS_OK ||
        !(hfov > 0 && hfov < 3.14159f && vfov > 0 && vfov < 3.14159f))
      throw DeviceError(uri_ + ": the driver reports no field of view for the " + StreamName(type) +
                        " stream and OpenNI2 carries no calibration: calibrate the camera");
    // Pinhole from the fields of view: the FOV spans the full image width / height, the principal point is
    // at the image centre, cx = (w - 1) / 2 with pixel centres at integer coordinates (OpenCV's convention).
    const VideoMode& mode = s->mode;
    const double fx = (mode.width / 2.0) / std::tan(hfov / 2.0);
    const double fy = (mode.height / 2.0) / std::tan(vfov / 2.0);
    double cx = (mode.width - 1) / 2.0, cy = (mode.height - 1) / 2.0;
    int width = mode.width, height = mode.height;
    if (options_.crop && streaming_ && s->selected) {  // a window of the full image
      cx -= options_.crop->x;
      cy -= options_.crop->y;
      width = options_.crop->width;
      height = options_.crop->height;
    }
    return CameraModel(ModelId::kPinhole, width, height, {fx, fy, cx, cy});
  });
}

std::vector<ControlInfo> Openni2Device::Controls() const {
  return OniThread::Get().Call([&]() -> std::vector<ControlInfo> {
    std::lock_guard<std::mutex> lock(control_);
    std::vector<ControlInfo> out;
    if (closed_) return out;
    out.push_back({"registration", 0, 1, 1, 0, true, "depth-to-colour registration as the driver reports it"});
    out.push_back({"sync", 0, 1, 1, 0, true, "depth/colour frame sync as OpenNI2 reports it"});
    if (const Stream* color = Find(StreamType::kColor)) {
      for (const ControlDef& c : kColorControls) {
        if (!oniStreamIsPropertySupported(color->handle, c.property)) continue;
        out.push_back({c.name, c.minimum, c.maximum, 1, 0, false, c.description});
      }
    }
    return out;
  });
}

double Openni2Device::GetControl(const std::string& name) const {
  return OniThread::Get().Call([&]() -> double {
    std::lock_guard<std::mutex> lock(control_);
    if (closed_) throw DeviceError(uri_ + ": the device is closed");
    if (name == "registration") {
      OniImageRegistrationMode mode = ONI_IMAGE_REGISTRATION_OFF;
      int size = sizeof mode;
      if (oniDeviceGetProperty(device_, ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION, &mode, &size) != ONI_STATUS_OK)
        return 0;
      return mode == ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR ? 1 : 0;
    }
    if (name == "sync") return oniDeviceGetDepthColorSyncEnabled(device_) ? 1 : 0;
    const Stream* color = Find(StreamType::kColor);
    for (const ControlDef& c : kColorControls) {
      if (name != c.name || color == nullptr || !oniStreamIsPropertySupported(color->handle, c.property)) continue;
      if (c.boolean) {
        OniBool v = FALSE;
        const OniStatus rc = GetStreamProperty(color->handle, c.property, &v);
        if (rc != ONI_STATUS_OK) Fail("cannot read " + name, rc);
        return v ? 1 : 0;
      }
      int v = 0;
      const OniStatus rc = GetStreamProperty(color->handle, c.property, &v);
      if (rc != ONI_STATUS_OK) Fail("cannot read " + name, rc);
      return v;
    }
    throw InvalidArgument("control: " + uri_ + " has no control '" + name + "'");
  });
}

void Openni2Device::SetControl(const std::string& name, double value) {
  return OniThread::Get().Call([&]() {
    std::lock_guard<std::mutex> lock(control_);
    if (closed_) throw DeviceError(uri_ + ": the device is closed");
    if (name == "registration" || name == "sync")
      throw InvalidArgument("control: '" + name + "' is read-only; request it with start(registration=..., sync=...)");
    const Stream* color = Find(StreamType::kColor);
    for (const ControlDef& c : kColorControls) {
      if (name != c.name || color == nullptr || !oniStreamIsPropertySupported(color->handle, c.property)) continue;
      if (!(value >= c.minimum && value <= c.maximum))
        throw InvalidArgument("value: " + name + " expects " + std::to_string(c.minimum) + " .. " +
                              std::to_string(c.maximum) + ", got " + std::to_string(value));
      const OniStatus rc = c.boolean
                               ? SetStreamProperty(color->handle, c.property, OniBool(value != 0 ? TRUE : FALSE))
                               : SetStreamProperty(color->handle, c.property, static_cast<int>(std::lround(value)));
      if (rc != ONI_STATUS_OK) Fail("cannot set " + name, rc);
      return;
    }
    throw InvalidArgument("control: " + uri_ + " has no control '" + name + "'");
  });
}

void Openni2Device::StartRecording(const std::string& path) {
  return OniThread::Get().Call([&]() {
    std::lock_guard<std::mutex> lock(control_);
    if (closed_) throw DeviceError(uri_ + ": the device is closed");
    if (!streaming_)
      throw InvalidArgument("start_recording: start " + uri_ + " first: OpenNI2 records started streams");
    if (recorder_ != nullptr) throw InvalidArgument("start_recording: " + uri_ + " is already recording");
    Require(!path.empty(), "path", "a .oni file name");
    // The streams pause while the recorder starts, so that it gets the first frame of every stream (it
    // drops frames until its own thread has taken the start request): recordings begin aligned.
    StopStreamsLocked();
    struct Restart {
      Openni2Device* self;
      ~Restart() {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        try {
          self->StartStreamsLocked();
        } catch (const DeviceError& e) {
          self->assembler_.Fail(e.what());
        }
      }
    } restart{this};
    recording_file_ = std::make_unique<AtomicFile>(path);  // checks the folder; OpenNI2 writes the temporary
    OniStatus rc = oniCreateRecorder(recording_file_->temp_path().c_str(), &recorder_);
    if (rc != ONI_STATUS_OK || recorder_ == nullptr) {
      recorder_ = nullptr;
      recording_file_.reset();
      Fail("cannot record to '" + path + "'", rc);
    }
    for (const Stream& s : streams_) {
      if (!s.selected) continue;
      rc = oniRecorderAttachStream(recorder_, s.handle, FALSE);  // lossless
      if (rc != ONI_STATUS_OK) {
        DestroyRecorderLocked();
        Fail(std::string("cannot record the ") + StreamName(s.type) + " stream", rc);
      }
    }
    rc = oniRecorderStart(recorder_);
    if (rc != ONI_STATUS_OK) {
      DestroyRecorderLocked();
      Fail("cannot start recording to '" + path + "'", rc);
    }
  });
}

// OpenNI2's recorder deadlocks when it is destroyed while a driver thread hands it a frame (the two lock
// the stream's recorder list and the recorder's stream list in opposite orders). So the streams pause:
// stop, destroy the recorder (which finishes the file), start again. Frames of the pause are not seen.
void Openni2Device::StopRecording() {
  return OniThread::Get().Call([&]() {
    std::lock_guard<std::mutex> lock(control_);
    if (recorder_ == nullptr) return;
    oniRecorderStop(recorder_);
    if (!streaming_) {
      DestroyRecorderLocked();
      RaiseRecordingErrorLocked();
      return;
    }
    StopStreamsLocked();
    DestroyRecorderLocked();
    StartStreamsLocked();
    RaiseRecordingErrorLocked();
  });
}

// Debian's OniFile player thread (PlayerDevice::MainLoop) walks the device's stream list without its lock, and
// oniStreamDestroy unlinks and frees list nodes: a destroy can free the node the thread is reading (SIGSEGV in
// libOniFile, seen about once in 25 closes of a played-out recording under load). While any stream runs, the
// thread walks the list all the time (at the end of a recording that does not loop it reads nothing and spins);
// once none runs, it walks it once per 10 ms sleep. So the streams are stopped first, the thread is given time to
// reach that sleep, and then they are destroyed together, well inside one sleep.
void Openni2Device::SettlePlayerLocked() {
  if (options_.playback) std::this_thread::sleep_for(std::chrono::milliseconds(25));
}

void Openni2Device::Close() {
  std::string recording_error;
  OniThread::Get().Call([&] {
    std::lock_guard<std::mutex> lock(control_);
    if (closed_) return;
    StopLocked();
    SettlePlayerLocked();
    closed_ = true;
    runtime_->Unwatch(this);
    for (Stream& s : streams_) oniStreamDestroy(s.handle);
    streams_.clear();
    if (device_ != nullptr) oniDeviceClose(device_);
    if (options_.playback) OpenRecordings().erase(oni_uri_);
    device_ = nullptr;
    recording_error = std::exchange(recording_error_, std::string());
  });
  runtime_.reset();  // off the OpenNI2 thread; frames still referenced keep OpenNI2 alive themselves
  if (!recording_error.empty()) throw DeviceError(recording_error);
}

void Openni2Device::Disconnected() {
  unplugged_ = true;
  assembler_.Fail("the device was disconnected");
}

void Openni2Device::ErrorState(int state) {
  assembler_.Fail("the driver reports error state " + std::to_string(state));
}

void Openni2Device::EndOfFile() { end_of_file_ = true; }

}  // namespace stereorig::devices::openni2
