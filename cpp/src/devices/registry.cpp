// OpenDevice / ListDevices over the backends compiled into this build.
#include <algorithm>

#include "devices/backend.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

using devices::Backend;

// Backends stereorig knows, with the Debian package that provides each one's library.
struct KnownBackend {
  const char* scheme;
  const char* package;
};
constexpr KnownBackend kKnown[] = {{"openni2", "libopenni2-dev"},
                                   {"freenect", "libfreenect-dev"},
                                   {"v4l2", "a Linux build (linux/videodev2.h)"},
                                   {"playback", "the playback sources"},
                                   {"stereo", "the stereo rig sources"}};

const std::vector<Backend>& CompiledBackends() {
  static const std::vector<Backend> backends = [] {
    std::vector<Backend> b;
#ifdef STEREORIG_HAVE_OPENNI2
    b.push_back(devices::MakeOpenni2Backend());
#endif
#ifdef STEREORIG_HAVE_FREENECT
    b.push_back(devices::MakeFreenectBackend());
#endif
#ifdef STEREORIG_HAVE_V4L2
    b.push_back(devices::MakeV4l2Backend());
#endif
#ifdef STEREORIG_HAVE_PLAYBACK
    b.push_back(devices::MakePlaybackBackend());
#endif
#ifdef STEREORIG_HAVE_RIG
    b.push_back(devices::MakeStereoRigBackend());
#endif
    return b;
  }();
  return backends;
}

const Backend* FindBackend(const std::string& scheme) {
  for (const Backend& b : CompiledBackends())
    if (b.scheme == scheme) return &b;
  return nullptr;
}

std::string SchemeList() {
  std::string s;
  for (const KnownBackend& k : kKnown) s += (s.empty() ? "" : ", ") + std::string(k.scheme) + "://";
  return s;
}

}  // namespace

std::vector<DeviceInfo> ListDevices() {
  std::vector<DeviceInfo> all;
  for (const Backend& b : CompiledBackends()) {
    std::vector<DeviceInfo> found = b.list();
    all.insert(all.end(), std::make_move_iterator(found.begin()), std::make_move_iterator(found.end()));
  }
  return all;
}

std::unique_ptr<Device> OpenDevice(const std::string& text, const DeviceOptions& options) {
  devices::Uri uri = devices::ParseUri(text);
  for (const auto& [key, value] : options) uri.query[key] = value;  // the caller's options win
  if (const Backend* b = FindBackend(uri.scheme)) return b->open(uri, uri.query);
  for (const KnownBackend& k : kKnown)
    if (uri.scheme == k.scheme)
      throw DeviceError(text + ": this stereorig was built without the " + k.scheme + " backend (install " + k.package +
                        " and rebuild)");
  throw InvalidArgument("uri: unknown backend '" + uri.scheme + "' in '" + text + "'; expected one of " + SchemeList());
}

std::vector<BackendInfo> Backends() {
  std::vector<BackendInfo> out;
  for (const KnownBackend& k : kKnown) {
    BackendInfo info;
    info.scheme = k.scheme;
    if (const Backend* b = FindBackend(k.scheme)) {
      info.available = true;
      info.detail = b->detail;
    } else {
      info.detail = std::string("not built (needs ") + k.package + ")";
    }
    out.push_back(info);
  }
  return out;
}

}  // namespace stereorig
