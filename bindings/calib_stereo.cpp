// Python bindings of the joint stereo calibration (calib layer).
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/calib/stereo_calibrate.h"
#include "stereorig/core/error.h"

namespace stereorig::py_bindings {
namespace {

std::vector<std::vector<Eigen::Vector3d>> Views3(py::handle obj, const char* name) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (py::handle item : obj) {
    const DoubleArray a = AsPoints(item, name, 3);
    std::vector<Eigen::Vector3d> v(static_cast<std::size_t>(a.shape(0)));
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = Eigen::Vector3d(a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]);
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<std::vector<Eigen::Vector2d>> Views2(py::handle obj, const char* name) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (py::handle item : obj) {
    const DoubleArray a = AsPoints(item, name, 2);
    std::vector<Eigen::Vector2d> v(static_cast<std::size_t>(a.shape(0)));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = Eigen::Vector2d(a.data()[2 * i], a.data()[2 * i + 1]);
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace

void init_calib_stereo(py::module_& m) {
  py::class_<StereoCalibrationResult>(m, "StereoCalibrationResult",
                                      "Raw result of stereorig._core.stereo_calibrate; see stereorig.stereo_calibrate.")
      .def_readonly("left", &StereoCalibrationResult::left)
      .def_readonly("right", &StereoCalibrationResult::right)
      .def_readonly("right_from_left", &StereoCalibrationResult::right_from_left)
      .def_property_readonly("R", [](const StereoCalibrationResult& r) { return ToNumpy(r.right_from_left.R); })
      .def_property_readonly("T", [](const StereoCalibrationResult& r) { return ToNumpyVector(r.right_from_left.t); })
      .def_property_readonly("E", [](const StereoCalibrationResult& r) { return ToNumpy(r.E); })
      .def_property_readonly("F", [](const StereoCalibrationResult& r) { return ToNumpy(r.F); })
      .def_readonly("rms", &StereoCalibrationResult::rms)
      .def_readonly("rms_left", &StereoCalibrationResult::rms_left)
      .def_readonly("rms_right", &StereoCalibrationResult::rms_right)
      .def_readonly("pairs", &StereoCalibrationResult::pairs)
      .def_readonly("per_pair_rms", &StereoCalibrationResult::per_pair_rms)
      .def_readonly("per_pair_epipolar_rms", &StereoCalibrationResult::per_pair_epipolar_rms)
      .def_readonly("left_from_board", &StereoCalibrationResult::left_from_board)
      .def_property_readonly("dropped",
                             [](const StereoCalibrationResult& r) {
                               std::vector<std::tuple<int, std::string>> out;
                               for (const auto& d : r.dropped) out.emplace_back(d.pair, d.reason);
                               return out;
                             })
      .def_readonly("param_names", &StereoCalibrationResult::param_names)
      .def_property_readonly("covariance", [](const StereoCalibrationResult& r) { return ToNumpy(r.covariance); })
      .def_property_readonly("std", [](const StereoCalibrationResult& r) { return ToNumpyVector(r.std); })
      .def_property_readonly("rotation_std",
                             [](const StereoCalibrationResult& r) { return ToNumpyVector(r.rotation_std); })
      .def_property_readonly("translation_std",
                             [](const StereoCalibrationResult& r) { return ToNumpyVector(r.translation_std); })
      .def_readonly("baseline_std", &StereoCalibrationResult::baseline_std)
      .def_readonly("sigma", &StereoCalibrationResult::sigma)
      .def_readonly("iterations", &StereoCalibrationResult::iterations);

  m.def(
      "stereo_calibrate",
      [](py::handle object_points, py::handle left_points, py::handle right_points, const CameraModel& left,
         const CameraModel& right, bool fix_intrinsics, bool fix_principal_point, bool fix_aspect_ratio,
         bool zero_tangent_dist, int num_radial, double max_pair_rotation_deg) {
        const auto X = Views3(object_points, "object_points");
        const auto l = Views2(left_points, "left_points");
        const auto r = Views2(right_points, "right_points");
        StereoCalibrateOptions o;
        o.fix_intrinsics = fix_intrinsics;
        for (CalibrateOptions* c : {&o.left, &o.right}) {
          c->fix_principal_point = fix_principal_point;
          c->fix_aspect_ratio = fix_aspect_ratio;
          c->zero_tangent_dist = zero_tangent_dist;
          c->num_radial = num_radial;
        }
        Require(max_pair_rotation_deg > 0, "max_pair_rotation_deg", "a positive angle in degrees");
        o.max_pair_rotation_deg = max_pair_rotation_deg;
        py::gil_scoped_release release;
        return StereoCalibrate(X, l, r, left, right, o);
      },
      py::arg("object_points"), py::arg("left_points"), py::arg("right_points"), py::arg("left"), py::arg("right"),
      py::arg("fix_intrinsics") = false, py::arg("fix_principal_point") = false, py::arg("fix_aspect_ratio") = false,
      py::arg("zero_tangent_dist") = false, py::arg("num_radial") = -1, py::arg("max_pair_rotation_deg") = 5.0);
}

}  // namespace stereorig::py_bindings
