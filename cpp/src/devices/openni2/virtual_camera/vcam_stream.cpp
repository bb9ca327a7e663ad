#include "virtual_camera/vcam_stream.h"

#include <cstring>

#include "virtual_camera/scene.h"

namespace stereorig::vcam {
namespace {

int BytesPerPixel(OniPixelFormat f) {
  switch (f) {
    case ONI_PIXEL_FORMAT_RGB888: return 3;
    case ONI_PIXEL_FORMAT_YUV422: return 2;
    default: return 2;  // DEPTH_1_MM, DEPTH_100_UM, GRAY16
  }
}

// Copies a property value of exactly sizeof(T) bytes; OpenNI2 passes sizes explicitly.
template <typename T>
OniStatus Put(const T& value, void* data, int* size) {
  if (*size != static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
  std::memcpy(data, &value, sizeof(T));
  return ONI_STATUS_OK;
}
template <typename T>
bool Take(const void* data, int size, T* value) {
  if (size != static_cast<int>(sizeof(T))) return false;
  std::memcpy(value, data, sizeof(T));
  return true;
}

}  // namespace

VcamStream::VcamStream(OniSensorType type, const std::vector<OniVideoMode>& modes, const DeviceClock* clock)
    : type_(type),
      modes_(modes),
      clock_(clock),
      mode_(modes.front()),
      hfov_(static_cast<float>(kDefaultHfov)),
      vfov_(static_cast<float>(kDefaultVfov)) {}

VcamStream::~VcamStream() { stop(); }

OniBool VcamStream::isPropertySupported(int id) {
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE:
    case ONI_STREAM_PROPERTY_CROPPING:
    case ONI_STREAM_PROPERTY_MIRRORING:
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
    case ONI_STREAM_PROPERTY_VERTICAL_FOV:
    case ONI_STREAM_PROPERTY_STRIDE: return TRUE;
    case ONI_STREAM_PROPERTY_MAX_VALUE:
    case ONI_STREAM_PROPERTY_MIN_VALUE: return type_ == ONI_SENSOR_DEPTH;
    case ONI_STREAM_PROPERTY_AUTO_EXPOSURE:
    case ONI_STREAM_PROPERTY_AUTO_WHITE_BALANCE:
    case ONI_STREAM_PROPERTY_EXPOSURE:
    case ONI_STREAM_PROPERTY_GAIN: return type_ == ONI_SENSOR_COLOR;
    default: return FALSE;
  }
}

OniStatus VcamStream::getProperty(int id, void* data, int* size) {
  std::lock_guard<std::mutex> lock(mutex_);
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: return Put(mode_, data, size);
    case ONI_STREAM_PROPERTY_CROPPING: return Put(cropping_, data, size);
    case ONI_STREAM_PROPERTY_MIRRORING: return Put(OniBool(mirror_ ? TRUE : FALSE), data, size);
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV: return Put(hfov_, data, size);
    case ONI_STREAM_PROPERTY_VERTICAL_FOV: return Put(vfov_, data, size);
    case ONI_STREAM_PROPERTY_STRIDE: {
      const int w = cropping_.enabled ? cropping_.width : mode_.resolutionX;
      return Put(w * BytesPerPixel(mode_.pixelFormat), data, size);
    }
    case ONI_STREAM_PROPERTY_MAX_VALUE:
      if (type_ != ONI_SENSOR_DEPTH) break;
      return Put(mode_.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM ? 65534 : 10000, data, size);
    case ONI_STREAM_PROPERTY_MIN_VALUE:
      if (type_ != ONI_SENSOR_DEPTH) break;
      return Put(0, data, size);
    case ONI_STREAM_PROPERTY_AUTO_EXPOSURE:
      if (type_ == ONI_SENSOR_COLOR) return Put(auto_exposure_, data, size);
      break;
    case ONI_STREAM_PROPERTY_AUTO_WHITE_BALANCE:
      if (type_ == ONI_SENSOR_COLOR) return Put(auto_white_balance_, data, size);
      break;
    case ONI_STREAM_PROPERTY_EXPOSURE:
      if (type_ == ONI_SENSOR_COLOR) return Put(exposure_, data, size);
      break;
    case ONI_STREAM_PROPERTY_GAIN:
      if (type_ == ONI_SENSOR_COLOR) return Put(gain_, data, size);
      break;
    default: break;
  }
  return ONI_STATUS_NOT_SUPPORTED;
}

OniStatus VcamStream::setProperty(int id, const void* data, int size) {
  std::lock_guard<std::mutex> lock(mutex_);
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: {
      OniVideoMode m;
      if (!Take(data, size, &m)) return ONI_STATUS_BAD_PARAMETER;
      if (running_) return ONI_STATUS_OUT_OF_FLOW;  // like a real sensor: change modes while stopped
      for (const OniVideoMode& offered : modes_) {
        if (offered.pixelFormat == m.pixelFormat && offered.resolutionX == m.resolutionX &&
            offered.resolutionY == m.resolutionY && offered.fps == m.fps) {
          mode_ = m;
          cropping_.enabled = FALSE;
          return ONI_STATUS_OK;
        }
      }
      return ONI_STATUS_NOT_SUPPORTED;
    }
    case ONI_STREAM_PROPERTY_CROPPING: {
      OniCropping c;
      if (!Take(data, size, &c)) return ONI_STATUS_BAD_PARAMETER;
      if (c.enabled) {
        const bool inside = c.originX >= 0 && c.originY >= 0 && c.width > 0 && c.height > 0 &&
                            c.originX + c.width <= mode_.resolutionX && c.originY + c.height <= mode_.resolutionY;
        // 4:2:2 pixels come in pairs: a window must not split one.
        const bool paired = mode_.pixelFormat != ONI_PIXEL_FORMAT_YUV422 || (c.originX % 2 == 0 && c.width % 2 == 0);
        if (!inside || !paired) return ONI_STATUS_BAD_PARAMETER;
      }
      cropping_ = c;
      return ONI_STATUS_OK;
    }
    case ONI_STREAM_PROPERTY_MIRRORING: {
      OniBool on;
      if (!Take(data, size, &on)) return ONI_STATUS_BAD_PARAMETER;
      mirror_ = on != FALSE;
      return ONI_STATUS_OK;
    }
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
    case ONI_STREAM_PROPERTY_VERTICAL_FOV: {
      float fov;
      if (!Take(data, size, &fov) || !(fov > 0.0f && fov < 3.1f)) return ONI_STATUS_BAD_PARAMETER;
      (id == ONI_STREAM_PROPERTY_HORIZONTAL_FOV ? hfov_ : vfov_) = fov;
      return ONI_STATUS_OK;
    }
    case ONI_STREAM_PROPERTY_AUTO_EXPOSURE:
    case ONI_STREAM_PROPERTY_AUTO_WHITE_BALANCE: {
      OniBool on;
      if (type_ != ONI_SENSOR_COLOR) break;
      if (!Take(data, size, &on)) return ONI_STATUS_BAD_PARAMETER;
      (id == ONI_STREAM_PROPERTY_AUTO_EXPOSURE ? auto_exposure_ : auto_white_balance_) = on ? TRUE : FALSE;
      return ONI_STATUS_OK;
    }
    case ONI_STREAM_PROPERTY_EXPOSURE:
    case ONI_STREAM_PROPERTY_GAIN: {
      int value;
      if (type_ != ONI_SENSOR_COLOR) break;
      if (!Take(data, size, &value) || value < 0) return ONI_STATUS_BAD_PARAMETER;
      (id == ONI_STREAM_PROPERTY_EXPOSURE ? exposure_ : gain_) = value;
      return ONI_STATUS_OK;
    }
    default: break;
  }
  return ONI_STATUS_NOT_SUPPORTED;
}

int VcamStream::getRequiredFrameSize() {
  std::lock_guard<std::mutex> lock(mutex_);
  return mode_.resolutionX * mode_.resolutionY * BytesPerPixel(mode_.pixelFormat);
}

OniStatus VcamStream::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_) return ONI_STATUS_OK;
  running_ = true;
  thread_ = std::thread([this] { Run(); });
  return ONI_STATUS_OK;
}

void VcamStream::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  wake_.notify_all();
  // Joined here, so no driver thread outlives its stream (unlike Debian's DummyDevice).
  if (thread_.joinable()) thread_.join();
}

void VcamStream::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t period = PeriodMicroseconds(mode_.fps);
  const auto since =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - clock_->origin);
  // The first frame is the next tick of the device clock after start.
  std::int64_t index = static_cast<std::int64_t>(static_cast<std::uint64_t>(since.count()) / period) + 1;
  while (running_) {
    const auto due = clock_->origin + std::chrono::microseconds(static_cast<std::int64_t>(period) * index);
    if (wake_.wait_until(lock, due, [this] { return !running_; })) break;
    if (!clock_->may_deliver()) {  // unplugged: no more frames, ever
      wake_.wait(lock, [this] { return !running_; });
      break;
    }
    lock.unlock();
    OniFrame* frame = getServices().acquireFrame();
    lock.lock();
    if (frame == nullptr) {
      ++index;
      continue;
    }
    Render(frame, index);
    lock.unlock();
    raiseNewFrame(frame);
    getServices().releaseFrame(frame);
    lock.lock();
    ++index;
  }
}

// Called with mutex_ held: fills `frame` with frame `index` of the scene in the current settings.
void VcamStream::Render(OniFrame* frame, std::int64_t index) {
  const int full_w = mode_.resolutionX, full_h = mode_.resolutionY;
  const View view{full_w, full_h, hfov_, vfov_};
  const bool crop = cropping_.enabled != FALSE;
  const int ox = crop ? cropping_.originX : 0, oy = crop ? cropping_.originY : 0;
  const int w = crop ? cropping_.width : full_w, h = crop ? cropping_.height : full_h;
  const int bpp = BytesPerPixel(mode_.pixelFormat);
  const auto source_u = [&](int x) { return mirror_ ? full_w - 1 - (ox + x) : ox + x; };

  auto* base = static_cast<std::uint8_t*>(frame->data);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = base + static_cast<std::size_t>(y) * w * bpp;
    const int v = oy + y;
    switch (mode_.pixelFormat) {
      case ONI_PIXEL_FORMAT_DEPTH_1_MM:
      case ONI_PIXEL_FORMAT_DEPTH_100_UM:
      case ONI_PIXEL_FORMAT_GRAY16: {
        auto* px = reinterpret_cast<std::uint16_t*>(row);
        for (int x = 0; x < w; ++x) {
          const int u = source_u(x);
          px[x] = mode_.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_1_MM     ? Depth1mm(view, u, v, index)
                  : mode_.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM ? Depth100um(view, u, v, index)
                                                                       : Ir(view, u, v, index);
        }
        break;
      }
      case ONI_PIXEL_FORMAT_RGB888:
        for (int x = 0; x < w; ++x) {
          const Rgb c = Color(view, source_u(x), v, index);
          row[3 * x] = c.r;
          row[3 * x + 1] = c.g;
          row[3 * x + 2] = c.b;
        }
        break;
      case ONI_PIXEL_FORMAT_YUV422:  // UYVY; both pixels of a pair share one colour (scene.h)
        for (int x = 0; x + 1 < w; x += 2) {
          std::uint8_t y0, y1, u, vv, u1, v1;
          RgbToYuv(Color(view, source_u(x), v, index), &y0, &u, &vv);
          RgbToYuv(Color(view, source_u(x + 1), v, index), &y1, &u1, &v1);
          row[2 * x] = u;
          row[2 * x + 1] = y0;
          row[2 * x + 2] = vv;
          row[2 * x + 3] = y1;
        }
        break;
      default: break;
    }
  }
  frame->sensorType = type_;
  frame->frameIndex = static_cast<int>(index);
  frame->timestamp = static_cast<std::uint64_t>(index) * PeriodMicroseconds(mode_.fps);
  frame->videoMode = mode_;
  frame->width = w;
  frame->height = h;
  frame->croppingEnabled = crop ? TRUE : FALSE;
  frame->cropOriginX = ox;
  frame->cropOriginY = oy;
  frame->stride = w * bpp;
  frame->dataSize = h * w * bpp;  // the recorder stores dataSize bytes
}

}  // namespace stereorig::vcam
