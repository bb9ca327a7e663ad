#pragma once
// One device API for every camera backend (OpenNI2, libfreenect, V4L2, recordings): open by URI, list the
// streams and their modes, start, read frame sets, ask for intrinsics and controls. No driver header appears
// here: backends live in cpp/src/devices/<backend>/ and compile only when their library is found.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "stereorig/camera/camera_model.h"

namespace stereorig {

enum class StreamType { kDepth, kColor, kIr };

// Pixel layouts as the driver offers them (VideoMode) and as frames are delivered (Frame). Delivered frames
// are normalized: colour is always kRgb888; depth is kDepth1mm, kDepth100um or kDepthRaw11 (Kinect's raw
// 11-bit disparity code, when asked for); IR is kGray16 or kGray8.
enum class PixelFormat {
  kDepth1mm,    // uint16, millimetres, 0 = no measurement
  kDepth100um,  // uint16, units of 100 micrometres, 0 = no measurement
  kDepthRaw11,  // uint16, Kinect v1 raw disparity code 0..2047 (2047 = no measurement)
  kRgb888,      // uint8 x3, R G B
  kYuv422,      // OpenNI2 UYVY
  kYuyv,        // YUYV 4:2:2
  kGray8,       // uint8
  kGray16,      // uint16
  kJpeg,        // compressed (MJPEG)
  kBayerGrbg,   // raw Bayer mosaics (V4L2 and Kinect colour)
  kBayerRggb,
  kBayerBggr,
  kBayerGbrg,
};

const char* StreamName(StreamType stream);           // "depth", "color", "ir"
StreamType StreamFromName(const std::string& name);  // throws InvalidArgument for other names
const char* PixelFormatName(PixelFormat format);     // "depth_1mm", "depth_100um", "depth_raw11", "rgb888", ...
PixelFormat PixelFormatFromName(const std::string& name);
// Bytes per pixel of an uncompressed format (2 for the 4:2:2 formats); 0 for kJpeg.
int BytesPerPixel(PixelFormat format);

struct VideoMode {
  int width = 0;
  int height = 0;
  double fps = 0;
  PixelFormat format = PixelFormat::kDepth1mm;
  bool operator==(const VideoMode& o) const {
    return width == o.width && height == o.height && fps == o.fps && format == o.format;
  }
};
std::string ToString(const VideoMode& mode);  // "640x480@30 depth_1mm"

// A request for a mode: unset fields match anything. The backend picks the first listed mode that matches.
// A frame rate matches within 0.5 %, so fps=30 finds a 30000/1001 (29.97, NTSC) mode and fps=60 a 59.94 one;
// among several matching rates the nearest wins.
struct ModeRequest {
  int width = 0;
  int height = 0;
  double fps = 0;
  std::optional<PixelFormat> format;
};
// Whether an offered rate matches a requested one (requested <= 0: any rate).
bool FrameRateMatches(double offered, double requested);
// The first of `modes` matching `request` (the nearest rate when several match); throws DeviceError naming the uri, the
// stream and the modes offered.
VideoMode SelectMode(const std::vector<VideoMode>& modes, const ModeRequest& request, const std::string& uri,
                     StreamType stream);

struct StreamInfo {
  StreamType type = StreamType::kDepth;
  std::vector<VideoMode> modes;  // as the driver lists them
  VideoMode default_mode;        // what Start uses when no mode is requested
};

struct DeviceInfo {
  std::string uri;      // what OpenDevice accepts, e.g. "openni2://1d27/0601@2/5" or "freenect://0"
  std::string backend;  // "openni2", "freenect", "v4l2", "playback", ...
  std::string name;     // product name
  std::string vendor;
  std::string serial;  // may be empty
  std::vector<StreamInfo> streams;
  // What opening found and worked around, e.g. a recording cut short (stereorig.open warns with each).
  std::vector<std::string> warnings;
  const StreamInfo* Find(StreamType type) const;
};

// One image from one stream. The pixels are shared, not copied: `data` keeps the driver's buffer alive (an
// OpenNI2 frame reference, a libfreenect buffer, a V4L2 mmap buffer copy) for as long as any Frame or numpy
// array holds it.
struct Frame {
  StreamType stream = StreamType::kDepth;
  PixelFormat format = PixelFormat::kDepth1mm;
  int width = 0;
  int height = 0;
  std::size_t stride = 0;                    // bytes per row
  std::shared_ptr<const std::uint8_t> data;  // first pixel of the first row
  double timestamp = 0;                      // device clock, seconds (recordings: the recorded device clock)
  double host_time = 0;                      // host CLOCK_MONOTONIC, seconds, when the frame reached stereorig
  std::int64_t index = -1;                   // the driver's frame number
  int sensor = 0;                            // which camera of a multi-camera device (stereo rig: 0 left, 1 right)
  // A header over the pixels (no copy): CV_16UC1, CV_8UC3, CV_8UC1 or CV_8UC2 (4:2:2).
  cv::Mat Mat() const;
};

// The frames of one instant, one per started stream.
struct FrameSet {
  std::vector<Frame> frames;
  std::int64_t index = -1;  // counts frame sets from 0 since Start; a gap means sets were dropped
  double skew = 0;          // stereo rig: right minus left timestamp of the pair, seconds (0 otherwise)
  const Frame* Find(StreamType type) const;
  const Frame* Find(StreamType type, int sensor) const;
};

// What Start asks for. Empty `streams` starts depth and colour where the device has them (IR only on request:
// PrimeSense and Kinect sensors cannot stream colour and IR together), else whatever it has, in default modes.
struct StartOptions {
  std::map<StreamType, ModeRequest> streams;
  bool registration = false;  // depth warped to the colour camera (OpenNI2: hardware, set after streams start)
  bool sync = false;          // hardware frame sync of depth and colour where the driver has it
  bool mirror = false;        // images flipped left-right (driver-side where possible)
  // Read policy. false: every frame set is queued (up to queue_size, then the oldest is dropped and counted).
  // true: Read returns the newest set and discards older ones (low latency; discarded sets are not "drops").
  bool latest = false;
  std::size_t queue_size = 16;
};

struct DeviceStats {
  std::int64_t frame_sets = 0;  // assembled since Start
  std::int64_t dropped = 0;     // sets lost because the queue was full (queue mode only)
  std::int64_t skipped = 0;     // sets discarded by latest mode
  std::int64_t unpaired = 0;    // frames replaced by a newer frame of their stream before their set completed
};

// A named device setting: exposure, gain, tilt, LED, ...; read-only ones report sensor values.
struct ControlInfo {
  std::string name;
  double minimum = 0;
  double maximum = 0;
  double step = 1;
  double default_value = 0;
  bool read_only = false;
  std::string description;
};

// Options for OpenDevice, from the URI's query string and from the caller (the caller's win). Values are
// strings; backends read them through OptionReader (devices/options.h), which rejects unknown names.
using DeviceOptions = std::map<std::string, std::string>;

class Device {
 public:
  virtual ~Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  virtual const DeviceInfo& Info() const = 0;
  // Starts the requested streams; throws DeviceError for a mode the device does not offer. A started device
  // must be stopped before it is started again.
  virtual void Start(const StartOptions& options) = 0;
  // Stops streaming; idempotent. Frames already handed out stay valid.
  virtual void Stop() = 0;
  virtual bool IsStreaming() const = 0;
  // The modes actually running (after Start), one per started stream.
  virtual std::map<StreamType, VideoMode> ActiveModes() const = 0;
  // The next frame set. Waits at most timeout_s seconds, then throws DeviceError("... timeout"). Returns
  // nullopt only at the end of a recording that does not loop. Throws DeviceError if the device was
  // unplugged or failed; the device can then be closed and opened again.
  virtual std::optional<FrameSet> Read(double timeout_s) = 0;
  virtual DeviceStats Stats() const = 0;
  // The camera of a stream in its active (or default) mode: a calibration when the device has one, else a
  // pinhole from the sensor's fields of view.
  virtual CameraModel Intrinsics(StreamType stream) const = 0;

  virtual std::vector<ControlInfo> Controls() const { return {}; }
  // Throws InvalidArgument for a name not in Controls() or a value outside its range.
  virtual double GetControl(const std::string& name) const;
  virtual void SetControl(const std::string& name, double value);

  // Native recording (OpenNI2: .oni) of the started streams; throws InvalidArgument where the backend has none.
  virtual void StartRecording(const std::string& path);
  virtual void StopRecording();

  // Stops and releases the device; idempotent. The destructor closes too.
  virtual void Close() = 0;

 protected:
  Device() = default;
};

// Every device of every compiled backend that is present now. Backends whose library is missing are skipped.
std::vector<DeviceInfo> ListDevices();
// Opens "<scheme>://<rest>[?key=value&...]". Throws DeviceError if the device is missing or the backend was
// not compiled in (naming the library), InvalidArgument for a malformed URI or an unknown option.
std::unique_ptr<Device> OpenDevice(const std::string& uri, const DeviceOptions& options = {});

// Compiled-in backends and whether each is usable, for `stereorig devices`.
struct BackendInfo {
  std::string scheme;
  bool available = false;
  std::string detail;  // library version, or why it is unavailable
};
std::vector<BackendInfo> Backends();

// Seconds on the host's monotonic clock (CLOCK_MONOTONIC): the clock of Frame::host_time.
double MonotonicSeconds();

}  // namespace stereorig
