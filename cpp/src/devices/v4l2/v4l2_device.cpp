#include "devices/v4l2/v4l2_device.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "devices/options.h"
#include "devices/v4l2/v4l2_errno.h"
#include "devices/v4l2/v4l2_formats.h"
#include "devices/v4l2/v4l2_inputs.h"
#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::v4l2 {
namespace {

bool IsDigits(const std::string& s) {
  return !s.empty() && s.size() < 6 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// v4l2:///dev/video0 -> /dev/video0; v4l2://0 -> /dev/video0; v4l2:// -> the first capture node.
std::string DevicePath(const Uri& uri) {
  if (IsDigits(uri.target)) return "/dev/video" + uri.target;
  if (!uri.target.empty()) {
    Require(uri.target[0] == '/', "uri", "v4l2:///dev/videoN (an absolute device path), got '" + uri.text + "'");
    return uri.target;
  }
  for (const std::string& node : VideoNodes()) {
    const int fd = ::open(node.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    Capabilities caps;
    const bool ok = QueryCapabilities(fd, &caps) && caps.capture;
    ::close(fd);
    if (ok) return node;
  }
  throw DeviceError(uri.text +
                    ": no device: no V4L2 video-capture node in /dev (is a camera plugged in, and "
                    "may this user open /dev/video*? Debian: group 'video')");
}

std::string NodeList() {
  std::string s;
  for (const std::string& n : VideoNodes()) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

bool Matches(const VideoMode& m, const ModeRequest& r) {
  return (!r.width || m.width == r.width) && (!r.height || m.height == r.height) && FrameRateMatches(m.fps, r.fps) &&
         (!r.format || m.format == *r.format);
}

}  // namespace

V4l2Device::V4l2Device(const Uri& uri, const DeviceOptions& options)
    : uri_("v4l2://" + DevicePath(uri)), path_(uri_.substr(7)), assembler_(uri_) {
  OptionReader reader(options, uri_);
  base_request_.width = reader.Int("width", 0);
  base_request_.height = reader.Int("height", 0);
  base_request_.fps = reader.Double("fps", 0);
  Require(base_request_.width >= 0 && base_request_.height >= 0 && base_request_.fps >= 0, "width/height/fps",
          "positive numbers (" + uri_ + ")");
  if (reader.Has("format")) {
    format_option_ = ParseFormatOption(reader.String("format", ""), uri_);
    base_request_.format = ModeFormat(*format_option_);
  }
  buffer_count_ = reader.Int("buffers", 4);
  Require(buffer_count_ >= 2 && buffer_count_ <= 32, "buffers",
          "2..32 capture buffers, got " + std::to_string(buffer_count_) + " (" + uri_ + ")");
  keep_raw_ = reader.Bool("raw", false);
  yuv_range_ = reader.String("yuv_range", "auto");
  Require(yuv_range_ == "auto" || yuv_range_ == "full" || yuv_range_ == "limited", "yuv_range",
          "'auto' (what the driver reports), 'full' or 'limited', got '" + yuv_range_ + "' (" + uri_ + ")");
  calibration_path_ = reader.String("calibration", "");
  const int input = reader.Int("input", -1);
  Require(input >= -1, "input", "an input index >= 0, got " + std::to_string(input) + " (" + uri_ + ")");
  const std::string standard = reader.String("standard", "");
  reader.RequireAllUsed();
  if (!calibration_path_.empty()) calibration_ = LoadCamera(calibration_path_);  // FormatError names the file

  fd_ = ::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    std::string why = ErrnoText(err);
    if (err == ENOENT) why = "no such device node (V4L2 nodes present: " + NodeList() + ")";
    if (err == EACCES) why += "; add the user to group 'video'";
    if (err == EBUSY) why += "; another program has the camera open";
    throw DeviceError(uri_ + ": no device: cannot open " + path_ + ": " + why);
  }
  try {
    if (!QueryCapabilities(fd_, &caps_))
      throw DeviceError(uri_ + ": no device: " + path_ + " is not a V4L2 device (VIDIOC_QUERYCAP failed)");
    if (!caps_.capture) {
      const bool mplane = caps_.device_caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE;
      throw DeviceError(uri_ + ": no device: " + path_ + " (" + caps_.card + ", driver " + caps_.driver + ") is " +
                        (mplane ? "a multi-planar capture node, which this backend does not read"
                                : "not a video-capture node with streaming I/O (an output, metadata or radio node?)"));
    }
    // The input and the standard decide the sizes and rates the node offers: select them first. Both are
    // driver state that stays after close, as with v4l2-ctl.
    if (input >= 0) SelectInput(fd_, input, uri_);
    if (!standard.empty()) SelectStandard(fd_, standard, uri_);
    all_modes_ = EnumerateModes(fd_);
    for (const NativeMode& m : all_modes_)
      if (m.listed) modes_.push_back(m);
    if (modes_.empty()) {
      std::string others;
      for (const std::string& f : UndecodableFormats(fd_)) others += (others.empty() ? "" : ", ") + f;
      throw DeviceError(uri_ + ": " + caps_.card + " offers no pixel format stereorig decodes (it offers: " +
                        (others.empty() ? "none" : others) + ")");
    }
    info_ = MakeDeviceInfo(uri_, caps_, all_modes_, DefaultMode(all_modes_));
    // The options' mode request, when given, is the default mode (and must exist).
    if (base_request_.width || base_request_.height || base_request_.fps > 0 || format_option_)
      info_.streams[0].default_mode = Choose(ModeRequest{}).mode;
    wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (wake_fd_ < 0) throw DeviceError(uri_ + ": eventfd failed: " + ErrnoText(errno));
  } catch (...) {
    CloseLocked();
    throw;
  }
}

V4l2Device::~V4l2Device() { Close(); }

// The options' request (width=, height=, fps=, format=) with the caller's fields on top; the first listed
// mode that matches (format=BGR3 picks among the BGR24 modes, which list as rgb888).
const NativeMode& V4l2Device::Choose(const ModeRequest& request) const {
  ModeRequest r = base_request_;
  if (request.width) r.width = request.width;
  if (request.height) r.height = request.height;
  if (request.fps > 0) r.fps = request.fps;
  std::optional<NativeFormat> native = format_option_;
  if (request.format) {
    r.format = request.format;
    if (native && ModeFormat(*native) != *request.format) native.reset();
  }
  std::vector<const NativeMode*> candidates;
  for (const NativeMode& m : all_modes_)
    if (native ? m.native == *native : m.listed) candidates.push_back(&m);
  // With nothing asked, the listed default.
  if (!r.width && !r.height && r.fps <= 0 && !r.format) {
    for (const NativeMode* m : candidates)
      if (m->mode == info_.streams[0].default_mode) return *m;
  }
  const NativeMode* best = nullptr;  // the first match, or the nearest rate when one was asked for
  for (const NativeMode* m : candidates) {
    if (!Matches(m->mode, r)) continue;
    if (!best) best = m;
    if (r.fps <= 0) break;
    if (std::abs(m->mode.fps - r.fps) < std::abs(best->mode.fps - r.fps)) best = m;
  }
  if (best) return *best;
  std::vector<VideoMode> offered;
  for (const NativeMode* m : candidates) offered.push_back(m->mode);
  SelectMode(offered, r, uri_, StreamOf(modes_));  // throws DeviceError listing the modes
  throw DeviceError(uri_ + ": internal: no mode chosen");
}

void V4l2Device::Start(const StartOptions& options) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  if (fd_ < 0) throw DeviceError(uri_ + ": the device is closed");
  if (streaming_) throw DeviceError(uri_ + ": already streaming; stop() before starting again");
  const StreamType type = info_.streams[0].type;
  ModeRequest request;
  for (const auto& [stream, r] : options.streams) {
    if (stream != type)
      throw DeviceError(uri_ + ": has no " + std::string(StreamName(stream)) + " stream (a V4L2 node has one " +
                        StreamName(type) + " stream)");
    request = r;
  }
  if (options.registration) throw DeviceError(uri_ + ": registration needs a depth stream; V4L2 has none");
  // sync (no second stream to sync with) and mirror (not a V4L2 standard) are ignored; see README.md.
  const NativeMode& native = Choose(request);
  Configure(native);
  AllocateBuffers();
  assembler_.Reset({type}, options.latest, options.queue_size);
  bad_frames_ = 0;
  v4l2_buf_type buf_type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(fd_, VIDIOC_STREAMON, &buf_type) != 0) {
    const int err = errno;
    ReleaseBuffers();
    assembler_.Stop();
    if (err == ENOSPC)
      throw DeviceError(uri_ + ": VIDIOC_STREAMON failed: " + ErrnoText(err) +
                        ": the USB bus cannot reserve the "
                        "bandwidth for " +
                        ToString(active_mode_) +
                        " (two cameras on one USB controller?). Use "
                        "format=MJPG, a lower resolution or a lower frame rate, or connect the cameras to "
                        "different USB controllers");
    throw DeviceError(uri_ + ": VIDIOC_STREAMON failed: " + ErrnoText(err));
  }
  uint64_t drain;
  while (::read(wake_fd_, &drain, sizeof drain) > 0) {
  }
  streaming_ = true;
  capture_ = std::thread(&V4l2Device::CaptureLoop, this);
}

void V4l2Device::Configure(const NativeMode& native) {
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(native.mode.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(native.mode.height);
  fmt.fmt.pix.pixelformat = native.fourcc;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (Xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) {
    const int err = errno;
    throw DeviceError(uri_ + ": VIDIOC_S_FMT " + ToString(native.mode) + " failed: " + ErrnoText(err) +
                      (err == EBUSY ? "; another program is streaming from this camera" : ""));
  }
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (pix.pixelformat != native.fourcc &&
      !(native.native == NativeFormat::kMjpeg && FromFourcc(pix.pixelformat) == native.native))
    throw DeviceError(uri_ + ": asked for pixel format " + FourccName(native.fourcc) + ", the driver applied " +
                      FourccName(pix.pixelformat));
  VideoMode applied = native.mode;
  applied.width = static_cast<int>(pix.width);
  applied.height = static_cast<int>(pix.height);

  // Frame rate: VIDIOC_S_PARM where the driver supports it, then read back.
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    if (native.interval_num && native.interval_den) {
      parm.parm.capture.timeperframe.numerator = native.interval_num;
      parm.parm.capture.timeperframe.denominator = native.interval_den;
      if (Xioctl(fd_, VIDIOC_S_PARM, &parm) != 0)
        throw DeviceError(uri_ + ": VIDIOC_S_PARM " + ToString(native.mode) + " failed: " + ErrnoText(errno));
    }
    const v4l2_fract& tpf = parm.parm.capture.timeperframe;
    if (tpf.numerator && tpf.denominator) applied.fps = static_cast<double>(tpf.denominator) / tpf.numerator;
  }
  if (applied.width != native.mode.width || applied.height != native.mode.height ||
      (native.mode.fps > 0 && std::abs(applied.fps - native.mode.fps) > 1e-3 * native.mode.fps))
    std::fprintf(stderr, "stereorig: %s: asked for %s, the driver applied %s (active_modes reports it)\n", uri_.c_str(),
                 ToString(native.mode).c_str(), ToString(applied).c_str());
  active_native_ = native;
  active_mode_ = applied;
  const std::size_t bpp =
      native.native == NativeFormat::kMjpeg
          ? 0
          : static_cast<std::size_t>(native.native == NativeFormat::kRgb24 || native.native == NativeFormat::kBgr24 ? 3
                                     : native.native == NativeFormat::kYuyv || native.native == NativeFormat::kUyvy ||
                                             native.native == NativeFormat::kY16
                                         ? 2
                                         : 1);
  stride_ = std::max<std::size_t>(pix.bytesperline, bpp * pix.width);
  yuv_ = YuvSpecOf(pix);
  if (yuv_range_ != "auto") yuv_.full_range = yuv_range_ == "full";
}

void V4l2Device::AllocateBuffers() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(buffer_count_);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(fd_, VIDIOC_REQBUFS, &req) != 0)
    throw DeviceError(uri_ + ": VIDIOC_REQBUFS (mmap) failed: " + ErrnoText(errno) +
                      (errno == EBUSY ? "; another program is streaming from this camera" : ""));
  if (req.count < 2) {
    ReleaseBuffers();
    throw DeviceError(uri_ + ": the driver granted " + std::to_string(req.count) + " capture buffers (2 needed)");
  }
  if (req.count != static_cast<std::uint32_t>(buffer_count_))
    std::fprintf(stderr, "stereorig: %s: asked for %d capture buffers, the driver granted %u\n", uri_.c_str(),
                 buffer_count_, req.count);
  buffers_.assign(req.count, Buffer{});
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (Xioctl(fd_, VIDIOC_QUERYBUF, &b) != 0) {
      const int err = errno;
      ReleaseBuffers();
      throw DeviceError(uri_ + ": VIDIOC_QUERYBUF failed: " + ErrnoText(err));
    }
    void* p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (p == MAP_FAILED) {
      const int err = errno;
      ReleaseBuffers();
      throw DeviceError(uri_ + ": mmap of a capture buffer failed: " + ErrnoText(err));
    }
    buffers_[i] = {p, b.length};
    if (Xioctl(fd_, VIDIOC_QBUF, &b) != 0) {
      const int err = errno;
      ReleaseBuffers();
      throw DeviceError(uri_ + ": VIDIOC_QBUF failed: " + ErrnoText(err));
    }
  }
}

void V4l2Device::ReleaseBuffers() {
  for (Buffer& b : buffers_)
    if (b.start) munmap(b.start, b.length);
  buffers_.clear();
  if (fd_ >= 0) {
    v4l2_requestbuffers req{};
    req.count = 0;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    Xioctl(fd_, VIDIOC_REQBUFS, &req);  // fails harmlessly after an unplug
  }
}

// The capture thread: sleeps in poll() until a buffer is ready or Stop writes the eventfd.
void V4l2Device::CaptureLoop() {
  const StreamType type = info_.streams[0].type;
  bool warned_clock = false;
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  for (;;) {
    const int r = poll(fds, 2, -1);
    if (r < 0) {
      if (errno == EINTR) continue;
      assembler_.Fail("device lost: poll failed: " + ErrnoText(errno));
      return;
    }
    if (fds[1].revents) return;  // Stop
    if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
      assembler_.Fail("device lost: the driver reports an error on " + path_ + " (unplugged?)");
      return;
    }
    if (!(fds[0].revents & POLLIN)) continue;
    for (;;) {  // every buffer that is ready
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      if (Xioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
        const int err = errno;
        if (err == EAGAIN) break;
        assembler_.Fail("device lost: VIDIOC_DQBUF failed: " + ErrnoText(err) +
                        (err == ENODEV || err == EIO ? " (unplugged?)" : ""));
        return;
      }
      const double host_time = MonotonicSeconds();
      // VIDIOC_QBUF below rewrites `b`: keep what the frame needs first.
      const std::uint32_t sequence = b.sequence, flags = b.flags;
      const timeval stamp = b.timestamp;
      Frame frame;
      bool ok = !(b.flags & V4L2_BUF_FLAG_ERROR) && b.index < buffers_.size();
      if (ok) {
        RawImage raw;
        raw.data = static_cast<const std::uint8_t*>(buffers_[b.index].start);
        raw.bytes =
            std::min<std::size_t>(b.bytesused ? b.bytesused : buffers_[b.index].length, buffers_[b.index].length);
        raw.width = active_mode_.width;
        raw.height = active_mode_.height;
        raw.stride = stride_;
        raw.format = active_native_.native;
        try {
          frame = Decode(raw, yuv_, keep_raw_, type);
        } catch (const InvalidArgument&) {
          ok = false;  // short or corrupt frame (USB hiccup): skipped, counted
        } catch (const std::exception& e) {
          assembler_.Fail(std::string("frame decoding failed: ") + e.what());
          return;
        }
      }
      if (b.index < buffers_.size() && Xioctl(fd_, VIDIOC_QBUF, &b) != 0) {
        const int err = errno;
        assembler_.Fail("device lost: VIDIOC_QBUF failed: " + ErrnoText(err) + " (unplugged?)");
        return;
      }
      if (!ok) {
        ++bad_frames_;
        continue;
      }
      if ((flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
        frame.timestamp = static_cast<double>(stamp.tv_sec) + 1e-6 * static_cast<double>(stamp.tv_usec);
      } else {
        if (!warned_clock)
          std::fprintf(stderr, "stereorig: %s: the driver gives no monotonic buffer timestamps; using host time\n",
                       uri_.c_str());
        warned_clock = true;
        frame.timestamp = host_time;
      }
      frame.host_time = host_time;
      frame.index = sequence;
      assembler_.Push(std::move(frame));
    }
  }
}

void V4l2Device::Stop() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  StopLocked();
}

void V4l2Device::StopLocked() {
  if (!streaming_) return;
  const uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof one) < 0) {
  }
  if (capture_.joinable()) capture_.join();
  v4l2_buf_type buf_type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  Xioctl(fd_, VIDIOC_STREAMOFF, &buf_type);  // errors ignored: after an unplug there is nothing to stop
  ReleaseBuffers();
  assembler_.Stop();
  streaming_ = false;
}

bool V4l2Device::IsStreaming() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return streaming_;
}

std::map<StreamType, VideoMode> V4l2Device::ActiveModes() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  if (!streaming_) return {};
  return {{info_.streams[0].type, active_mode_}};
}

CameraModel V4l2Device::Intrinsics(StreamType stream) const {
  if (stream != info_.streams[0].type)
    throw DeviceError(uri_ + ": has no " + std::string(StreamName(stream)) + " stream");
  VideoMode mode = info_.streams[0].default_mode;
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (streaming_) mode = active_mode_;
  }
  if (!calibration_)
    throw DeviceError(uri_ +
                      ": a webcam carries no calibration; calibrate it (stereorig calibrate, with a "
                      "chessboard) and open it with calibration=FILE (ROS or OpenCV YAML)");
  if (calibration_->width() != mode.width || calibration_->height() != mode.height)
    throw DeviceError(uri_ + ": the calibration " + calibration_path_ + " is for " +
                      std::to_string(calibration_->width()) + "x" + std::to_string(calibration_->height()) +
                      ", the stream is " + std::to_string(mode.width) + "x" + std::to_string(mode.height) +
                      " (sensor crops differ between modes: calibrate at this size)");
  return *calibration_;
}

std::vector<ControlInfo> V4l2Device::Controls() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  if (fd_ < 0) throw DeviceError(uri_ + ": the device is closed");
  std::vector<ControlInfo> out;
  for (const Control& c : EnumerateControls(fd_)) out.push_back(c.info);
  return out;
}

Control V4l2Device::FindControl(const std::string& name) const {
  if (fd_ < 0) throw DeviceError(uri_ + ": the device is closed");
  const std::vector<Control> controls = EnumerateControls(fd_);
  for (const Control& c : controls)
    if (c.info.name == name) return c;
  std::string names;
  for (const Control& c : controls) names += (names.empty() ? "" : ", ") + c.info.name;
  throw InvalidArgument("control: '" + name + "' is not a control of " + uri_ + "; expected one of " +
                        (names.empty() ? "(none)" : names));
}

double V4l2Device::GetControl(const std::string& name) const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return ReadControl(fd_, FindControl(name), uri_);
}

void V4l2Device::SetControl(const std::string& name, double value) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  WriteControl(fd_, FindControl(name), value, uri_);
}

void V4l2Device::Close() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  CloseLocked();
}

void V4l2Device::CloseLocked() {
  StopLocked();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (wake_fd_ >= 0) ::close(wake_fd_);
  wake_fd_ = -1;
}

}  // namespace stereorig::devices::v4l2
