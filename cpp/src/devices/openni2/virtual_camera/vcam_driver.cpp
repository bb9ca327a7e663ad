// The stereorig virtual camera: an OpenNI2 driver (libStereorigVirtualCamera.so) for a structured-light
// camera that does not exist. It announces one device, URI "stereorig-vcam/0", with depth, colour and IR
// streams rendered from the analytic scene in scene.h; see cpp/src/devices/openni2/README.md.
//
// Fault injection, read when the device is opened:
//  STEREORIG_VCAM_UNPLUG_AFTER=N  the device delivers N frames in total (all streams together), then behaves
//                                 like an unplugged camera: its streams stop and the driver reports the
//                                 device disconnected. Opening the URI again re-announces it.
//  STEREORIG_VCAM_STALL_AFTER=N   the streams stop after N frames in total, without any event (a hung
//                                 camera: readers time out).
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "virtual_camera/vcam_stream.h"

namespace stereorig::vcam {
namespace {

constexpr const char* kUri = "stereorig-vcam/0";

OniVideoMode Mode(OniPixelFormat f, int w, int h, int fps) {
  OniVideoMode m;
  m.pixelFormat = f;
  m.resolutionX = w;
  m.resolutionY = h;
  m.fps = fps;
  return m;
}

// The modes each sensor offers; the first is the default.
std::vector<OniVideoMode> ModesOf(OniSensorType type) {
  switch (type) {
    case ONI_SENSOR_DEPTH:
      return {Mode(ONI_PIXEL_FORMAT_DEPTH_1_MM, 640, 480, 30), Mode(ONI_PIXEL_FORMAT_DEPTH_100_UM, 640, 480, 30),
              Mode(ONI_PIXEL_FORMAT_DEPTH_1_MM, 320, 240, 30), Mode(ONI_PIXEL_FORMAT_DEPTH_100_UM, 320, 240, 30),
              Mode(ONI_PIXEL_FORMAT_DEPTH_1_MM, 320, 240, 60)};
    case ONI_SENSOR_COLOR:
      return {Mode(ONI_PIXEL_FORMAT_RGB888, 640, 480, 30), Mode(ONI_PIXEL_FORMAT_YUV422, 640, 480, 30),
              Mode(ONI_PIXEL_FORMAT_RGB888, 320, 240, 30), Mode(ONI_PIXEL_FORMAT_YUV422, 320, 240, 30),
              Mode(ONI_PIXEL_FORMAT_RGB888, 320, 240, 60)};
    default: return {Mode(ONI_PIXEL_FORMAT_GRAY16, 640, 480, 30), Mode(ONI_PIXEL_FORMAT_GRAY16, 320, 240, 30)};
  }
}

class VcamDriver;

class VcamDevice : public oni::driver::DeviceBase {
 public:
  VcamDevice(VcamDriver* driver, long unplug_after, long stall_after);
  OniStatus getSensorInfoList(OniSensorInfo** sensors, int* count) override {
    *sensors = sensors_.data();
    *count = static_cast<int>(sensors_.size());
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    for (std::size_t i = 0; i < sensors_.size(); ++i)
      if (sensors_[i].sensorType == type) return new VcamStream(type, modes_[i], &clock_);
    return nullptr;
  }
  void destroyStream(oni::driver::StreamBase* stream) override { delete stream; }

  OniBool isPropertySupported(int id) override {
    return id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || id == ONI_DEVICE_PROPERTY_SERIAL_NUMBER ||
           id == ONI_DEVICE_PROPERTY_DRIVER_VERSION;
  }
  OniStatus getProperty(int id, void* data, int* size) override;
  OniStatus setProperty(int id, const void* data, int size) override;
  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode) override { return TRUE; }

 private:
  bool MayDeliver();

  VcamDriver* driver_;
  const long unplug_after_;  // < 0: never
  const long stall_after_;   // < 0: never
  std::atomic<long> delivered_{0};
  std::atomic<bool> unplugged_{false};
  std::atomic<int> registration_{ONI_IMAGE_REGISTRATION_OFF};
  DeviceClock clock_;
  std::vector<std::vector<OniVideoMode>> modes_;
  std::vector<OniSensorInfo> sensors_;
};

class VcamDriver : public oni::driver::DriverBase {
 public:
  explicit VcamDriver(OniDriverServices* services) : DriverBase(services) {
    std::memset(&info_, 0, sizeof info_);
    std::strncpy(info_.uri, kUri, sizeof info_.uri - 1);
    std::strncpy(info_.vendor, "stereorig", sizeof info_.vendor - 1);
    std::strncpy(info_.name, "Virtual structured-light camera", sizeof info_.name - 1);
  }

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state_changed, void* cookie) override {
    DriverBase::initialize(connected, disconnected, state_changed, cookie);
    Announce();
    return ONI_STATUS_OK;
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    if (uri == nullptr || std::strcmp(uri, kUri) != 0) return nullptr;
    const auto env = [](const char* name) {
      const char* value = std::getenv(name);
      return value && *value ? std::strtol(value, nullptr, 10) : -1L;
    };
    return new VcamDevice(this, env("STEREORIG_VCAM_UNPLUG_AFTER"), env("STEREORIG_VCAM_STALL_AFTER"));
  }
  void deviceClose(oni::driver::DeviceBase* device) override { delete device; }

  // OpenNI2 asks every driver about a URI it does not know (oniDeviceOpen after an unplug): re-announce.
  OniStatus tryDevice(const char* uri) override {
    if (uri == nullptr || std::strcmp(uri, kUri) != 0) return ONI_STATUS_ERROR;
    Announce();
    return ONI_STATUS_OK;
  }
  void shutdown() override {}

  // The streams already share one clock (vcam_stream.h); any non-null handle means "synchronized".
  void* enableFrameSync(oni::driver::StreamBase** /*streams*/, int count) override {
    return count > 0 ? &sync_token_ : nullptr;
  }
  void disableFrameSync(void* /*group*/) override {}

  void Unplugged() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!announced_) return;
      announced_ = false;
    }
    deviceDisconnected(&info_);
  }

 private:
  void Announce() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (announced_) return;
      announced_ = true;
    }
    deviceConnected(&info_);
  }

  std::mutex mutex_;
  bool announced_ = false;
  OniDeviceInfo info_;  // must outlive every announcement: OpenNI2 keeps pointers to it
  int sync_token_ = 0;
};

VcamDevice::VcamDevice(VcamDriver* driver, long unplug_after, long stall_after)
    : driver_(driver), unplug_after_(unplug_after), stall_after_(stall_after) {
  clock_.origin = std::chrono::steady_clock::now();
  clock_.may_deliver = [this] { return MayDeliver(); };
  for (OniSensorType type : {ONI_SENSOR_DEPTH, ONI_SENSOR_COLOR, ONI_SENSOR_IR}) modes_.push_back(ModesOf(type));
  const OniSensorType types[] = {ONI_SENSOR_DEPTH, ONI_SENSOR_COLOR, ONI_SENSOR_IR};
  for (std::size_t i = 0; i < modes_.size(); ++i) {
    OniSensorInfo s;
    s.sensorType = types[i];
    s.numSupportedVideoModes = static_cast<int>(modes_[i].size());
    s.pSupportedVideoModes = modes_[i].data();
    sensors_.push_back(s);
  }
}

bool VcamDevice::MayDeliver() {
  if (unplugged_) return false;
  const long n = delivered_.fetch_add(1);
  if (stall_after_ >= 0 && n >= stall_after_) return false;
  if (unplug_after_ >= 0 && n >= unplug_after_) {
    if (!unplugged_.exchange(true)) driver_->Unplugged();
    return false;
  }
  return true;
}

OniStatus VcamDevice::getProperty(int id, void* data, int* size) {
  switch (id) {
    case ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION: {
      if (*size != static_cast<int>(sizeof(OniImageRegistrationMode))) return ONI_STATUS_BAD_PARAMETER;
      const OniImageRegistrationMode mode = static_cast<OniImageRegistrationMode>(registration_.load());
      std::memcpy(data, &mode, sizeof mode);
      return ONI_STATUS_OK;
    }
    case ONI_DEVICE_PROPERTY_SERIAL_NUMBER: {
      const char serial[] = "VCAM0001";
      if (*size < static_cast<int>(sizeof serial)) return ONI_STATUS_BAD_PARAMETER;
      std::memcpy(data, serial, sizeof serial);
      *size = static_cast<int>(sizeof serial);
      return ONI_STATUS_OK;
    }
    case ONI_DEVICE_PROPERTY_DRIVER_VERSION: {
      if (*size != static_cast<int>(sizeof(OniVersion))) return ONI_STATUS_BAD_PARAMETER;
      const OniVersion v{0, 1, 0, 0};
      std::memcpy(data, &v, sizeof v);
      return ONI_STATUS_OK;
    }
    default: return ONI_STATUS_NOT_SUPPORTED;
  }
}

OniStatus VcamDevice::setProperty(int id, const void* data, int size) {
  if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION) return ONI_STATUS_NOT_SUPPORTED;
  if (size != static_cast<int>(sizeof(OniImageRegistrationMode))) return ONI_STATUS_BAD_PARAMETER;
  OniImageRegistrationMode mode;
  std::memcpy(&mode, data, sizeof mode);
  if (mode != ONI_IMAGE_REGISTRATION_OFF && mode != ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR)
    return ONI_STATUS_BAD_PARAMETER;
  registration_ = mode;  // the virtual cameras share one optical centre: no pixel changes (scene.h)
  return ONI_STATUS_OK;
}

}  // namespace
}  // namespace stereorig::vcam

ONI_EXPORT_DRIVER(stereorig::vcam::VcamDriver)
