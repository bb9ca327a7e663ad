#include "devices/freenect/freenect_library.h"

#include <dlfcn.h>

namespace stereorig::devices::freenect {
namespace {

template <typename Fn>
void Resolve(void* handle, const char* name, Fn* fn) {
  *fn = handle ? reinterpret_cast<Fn>(dlsym(handle, name)) : nullptr;
}

Library Probe() {
  Library lib;
  Dl_info info{};
  // The library that the dynamic loader bound freenect_init to (the real one or fakenect).
  if (dladdr(reinterpret_cast<void*>(&freenect_init), &info) && info.dli_fname) lib.path = info.dli_fname;
  // RTLD_NOLOAD: only a handle on the copy already mapped; dlsym on it (not RTLD_DEFAULT) also works when
  // libstereorig itself was loaded RTLD_LOCAL, as Python extension modules are.
  void* handle = lib.path.empty() ? nullptr : dlopen(lib.path.c_str(), RTLD_LAZY | RTLD_NOLOAD);
  Resolve(handle, "freenect_list_device_attributes", &lib.list_device_attributes);
  Resolve(handle, "freenect_free_device_attributes", &lib.free_device_attributes);
  Resolve(handle, "freenect_copy_registration", &lib.copy_registration);
  Resolve(handle, "freenect_destroy_registration", &lib.destroy_registration);
  Resolve(handle, "freenect_set_flag", &lib.set_flag);
  if (handle) dlclose(handle);  // drops only the reference RTLD_NOLOAD added
  // Every real libfreenect since 0.2 exports freenect_list_device_attributes; fakenect does not.
  lib.is_fakenect = lib.path.find("fakenect") != std::string::npos || !lib.list_device_attributes;
#ifdef STEREORIG_FREENECT_VERSION
  const std::string version = STEREORIG_FREENECT_VERSION;
#else
  const std::string version = "?";
#endif
  lib.description = lib.is_fakenect ? "fakenect (libfreenect " + version + " replay library, " + lib.path + ")"
                                    : "libfreenect " + version + " (" + lib.path + ")";
  return lib;
}

}  // namespace

const Library& GetLibrary() {
  static const Library library = Probe();
  return library;
}

}  // namespace stereorig::devices::freenect
