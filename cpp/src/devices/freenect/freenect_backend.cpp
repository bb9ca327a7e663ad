// The freenect:// scheme: Kinect v1 through libfreenect (or fakenect's replay of a dump folder).
#include <memory>

#include "devices/backend.h"
#include "devices/freenect/fakenect_dump.h"
#include "devices/freenect/freenect_device.h"
#include "devices/freenect/freenect_library.h"
#include "devices/freenect/freenect_modes.h"
#include "stereorig/core/error.h"

namespace stereorig::devices {
namespace {

using freenect::GetLibrary;

std::vector<DeviceInfo> ListKinects() {
  const freenect::Library& lib = GetLibrary();
  std::vector<DeviceInfo> found;
  if (lib.is_fakenect) {
    // fakenect claims one device whatever happens; there is one only when FAKENECT_PATH holds a valid dump.
    try {
      const freenect::FakenectDump dump = freenect::CheckFakenectDump("freenect://0");
      found.push_back(freenect::MakeDeviceInfo("freenect://0", "", "Kinect v1 (fakenect replay of " + dump.path + ")",
                                               PixelFormat::kDepth1mm));
    } catch (const DeviceError&) {
    }
    return found;
  }
  freenect_context* ctx = nullptr;
  if (freenect_init(&ctx, nullptr) < 0 || !ctx) return found;  // no usable USB stack: no Kinect
  freenect_set_log_level(ctx, FREENECT_LOG_FATAL);
  freenect_select_subdevices(ctx, static_cast<freenect_device_flags>(FREENECT_DEVICE_MOTOR | FREENECT_DEVICE_CAMERA));
  std::vector<std::string> serials;
  freenect_device_attributes* list = nullptr;
  if (lib.list_device_attributes && lib.free_device_attributes && lib.list_device_attributes(ctx, &list) >= 0) {
    for (freenect_device_attributes* a = list; a; a = a->next)
      serials.push_back(a->camera_serial ? a->camera_serial : "");
    lib.free_device_attributes(list);
  } else {
    const int count = freenect_num_devices(ctx);
    serials.resize(count > 0 ? static_cast<std::size_t>(count) : 0);
  }
  freenect_shutdown(ctx);
  for (std::size_t i = 0; i < serials.size(); ++i)
    found.push_back(
        freenect::MakeDeviceInfo("freenect://" + std::to_string(i), serials[i], "Kinect v1", PixelFormat::kDepth1mm));
  return found;
}

}  // namespace

Backend MakeFreenectBackend() {
  Backend b;
  b.scheme = "freenect";
  b.detail = GetLibrary().description;
  b.list = &ListKinects;
  b.open = [](const Uri& uri, const DeviceOptions& options) -> std::unique_ptr<Device> {
    return std::make_unique<freenect::FreenectDevice>(uri, options);
  };
  return b;
}

}  // namespace stereorig::devices
