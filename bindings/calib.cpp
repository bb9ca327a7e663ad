// Python bindings of the calib layer.
#include "modules.h"

namespace stereorig::py_bindings {
void init_calib(pybind11::module_& m) { (void)m; }
}  // namespace stereorig::py_bindings
