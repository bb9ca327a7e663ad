// Python bindings of the stereo layer.
#include "modules.h"

namespace stereorig::py_bindings {
void init_stereo(pybind11::module_& m) { (void)m; }
}  // namespace stereorig::py_bindings
