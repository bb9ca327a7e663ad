#pragma once
// One init function per C++ module; each lives in its own translation unit (bindings/<module>.cpp).
#include <pybind11/pybind11.h>

namespace stereorig::py_bindings {
void init_core_files(pybind11::module_& m);
// Last: refuses `Cls.__new__(Cls)` on every class registered before it (bindings/new_guard.cpp).
void guard_new_without_init(pybind11::module_& m);
void init_camera(pybind11::module_& m);
void init_io(pybind11::module_& m);
void init_image(pybind11::module_& m);
void init_calib(pybind11::module_& m);
void init_calib_detect(pybind11::module_& m);
void init_calib_stereo(pybind11::module_& m);
void init_stereo(pybind11::module_& m);
void init_stereo_geometry(pybind11::module_& m);
void init_stereo_rectify(pybind11::module_& m);
void init_devices(pybind11::module_& m);
void init_devices_color(pybind11::module_& m);
void init_depth(pybind11::module_& m);
void init_depth_structured_light(pybind11::module_& m);
void init_depth_calibration(pybind11::module_& m);
}  // namespace stereorig::py_bindings
