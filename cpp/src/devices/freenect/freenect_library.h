#pragma once
// Which libfreenect the process runs against, and the functions that only some builds export.
//
// libstereorig links libfreenect.so.0.5, but at run time the loader may hand it fakenect instead (a drop-in
// with the same soname that replays a dump folder; LD_LIBRARY_PATH=/usr/lib/<triplet>/fakenect). fakenect
// 0.5.3 exports only the core streaming API: no freenect_list_device_attributes, no registration functions,
// no freenect_set_flag. Calling any of them directly would abort the process with "symbol lookup error", so
// they are resolved here with dlsym on the library that really provides freenect_init, and are null when
// absent.
#include <string>

#include <libfreenect.h>
#include <libfreenect_registration.h>

namespace stereorig::devices::freenect {

struct Library {
  bool is_fakenect = false;  // the replay library is loaded (by file name, or by its missing symbols)
  std::string path;          // file of the loaded libfreenect
  std::string description;   // for `stereorig devices`

  int (*list_device_attributes)(freenect_context*, freenect_device_attributes**) = nullptr;
  void (*free_device_attributes)(freenect_device_attributes*) = nullptr;
  freenect_registration (*copy_registration)(freenect_device*) = nullptr;
  int (*destroy_registration)(freenect_registration*) = nullptr;
  int (*set_flag)(freenect_device*, freenect_flag, freenect_flag_value) = nullptr;
};

// Probed once per process (thread-safe).
const Library& GetLibrary();

}  // namespace stereorig::devices::freenect
