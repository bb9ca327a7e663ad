#pragma once
#include <pybind11/pybind11.h>

namespace stereorig::py_bindings {
// Registers stereorig.Error & co. and the translator from C++ exceptions (see core/error.h).
void init_errors(pybind11::module_& m);
}  // namespace stereorig::py_bindings
