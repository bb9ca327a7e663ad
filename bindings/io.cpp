// Python bindings of cpp/src/camera/io: calibration files.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/camera/io.h"

namespace stereorig::py_bindings {

void init_io(py::module_& m) {
  py::class_<StereoRectification>(m, "StereoRectification", "R1 R2 P1 P2 Q of a rectified stereo pair.")
      .def(py::init<>())
      .def_readwrite("R1", &StereoRectification::R1)
      .def_readwrite("R2", &StereoRectification::R2)
      .def_readwrite("P1", &StereoRectification::P1)
      .def_readwrite("P2", &StereoRectification::P2)
      .def_readwrite("Q", &StereoRectification::Q);

  py::class_<Calibration>(m, "Calibration", R"doc(
Everything a calibration file holds: cameras, the chain of poses between consecutive cameras
(cam_from_prev[k] maps camera k to camera k+1: for a stereo pair, right_from_left = OpenCV's R, T),
and an optional stereo rectification.
)doc")
      .def(py::init<>())
      .def_readwrite("cameras", &Calibration::cameras)
      .def_readwrite("cam_from_prev", &Calibration::cam_from_prev)
      .def_readwrite("rectification", &Calibration::rectification)
      .def_property_readonly("format",
                             [](const Calibration& c) { return std::string(CalibrationFormatName(c.format)); });

  m.def("load_calibration", [](const std::string& path) { return LoadCalibration(path); }, py::arg("path"));
  m.def(
      "load_camera", [](const std::string& path, int index) { return LoadCamera(path, index); }, py::arg("path"),
      py::arg("index") = 0);
  m.def(
      "save_calibration",
      [](const Calibration& c, const std::string& path, const std::string& format) {
        SaveCalibration(c, path, ParseCalibrationFormat(format));
      },
      py::arg("calibration"), py::arg("path"), py::arg("format") = "auto");
  m.def(
      "save_camera",
      [](const CameraModel& c, const std::string& path, const std::string& format) {
        SaveCamera(c, path, ParseCalibrationFormat(format));
      },
      py::arg("camera"), py::arg("path"), py::arg("format") = "auto");
  m.def(
      "detect_calibration_format",
      [](const std::string& path) { return std::string(CalibrationFormatName(DetectCalibrationFormat(path))); },
      py::arg("path"));
}

}  // namespace stereorig::py_bindings
