// stereorig._core: the compiled half of the Python package (the facade is python/stereorig/).
#include "errors.h"
#include "modules.h"
#include "stereorig/version.h"

PYBIND11_MODULE(_core, m) {
  namespace b = stereorig::py_bindings;
  m.doc() = "stereorig C++ core";
  m.attr("__version__") = STEREORIG_VERSION;
  b::init_errors(m);
  b::init_core_files(m);
  b::init_camera(m);
  b::init_io(m);
  b::init_image(m);
  b::init_calib_detect(m);
  b::init_calib(m);
  b::init_calib_stereo(m);
  b::init_stereo(m);
  b::init_stereo_geometry(m);
  b::init_stereo_rectify(m);
  b::init_devices(m);
  b::init_devices_color(m);
  b::init_depth(m);
  b::init_depth_structured_light(m);
  b::init_depth_calibration(m);
  b::guard_new_without_init(m);
}
