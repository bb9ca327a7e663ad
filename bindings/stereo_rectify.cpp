// Python bindings of stereo rectification (calibrated: Bouguet; uncalibrated: Hartley).
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/rectify.h"

namespace stereorig::py_bindings {
namespace {

std::tuple<int, int, int, int> Roi(const PixelRect& r) { return {r.x, r.y, r.width, r.height}; }

Rigid3d AsPose(py::handle R, py::handle T) { return Rigid3d(AsMatrix3(R, "R"), AsVector3(T, "T")); }

}  // namespace

void init_stereo_rectify(py::module_& m) {
  py::class_<StereoRectifyResult>(m, "StereoRectifyResult", "R1 R2 P1 P2 Q and valid ROIs of a rectified pair.")
      .def_property_readonly("R1", [](const StereoRectifyResult& r) { return ToNumpy(r.rectification.R1); })
      .def_property_readonly("R2", [](const StereoRectifyResult& r) { return ToNumpy(r.rectification.R2); })
      .def_property_readonly("P1", [](const StereoRectifyResult& r) { return ToNumpy(r.rectification.P1); })
      .def_property_readonly("P2", [](const StereoRectifyResult& r) { return ToNumpy(r.rectification.P2); })
      .def_property_readonly("Q", [](const StereoRectifyResult& r) { return ToNumpy(r.rectification.Q); })
      .def_readonly("rectification", &StereoRectifyResult::rectification)
      .def_property_readonly("roi1", [](const StereoRectifyResult& r) { return Roi(r.roi1); })
      .def_property_readonly("roi2", [](const StereoRectifyResult& r) { return Roi(r.roi2); })
      .def_property_readonly("size", [](const StereoRectifyResult& r) { return std::make_tuple(r.width, r.height); })
      .def_readonly("vertical", &StereoRectifyResult::vertical)
      .def_readonly("baseline", &StereoRectifyResult::baseline);

  m.def(
      "stereo_rectify",
      [](const CameraModel& left, const CameraModel& right, py::handle R, py::handle T, double alpha,
         bool zero_disparity, py::handle new_size) {
        StereoRectifyOptions o;
        o.alpha = alpha;
        o.zero_disparity = zero_disparity;
        if (!new_size.is_none()) {
          const cv::Size s = AsSize(new_size, "new_size");
          o.new_width = s.width, o.new_height = s.height;
        }
        return StereoRectify(left, right, AsPose(R, T), o);
      },
      py::arg("left"), py::arg("right"), py::arg("R"), py::arg("T"), py::arg("alpha") = -1.0,
      py::arg("zero_disparity") = true, py::arg("new_size") = py::none());

  m.def(
      "stereo_rectify_uncalibrated",
      [](py::handle left, py::handle right, py::handle F, py::handle image_size, double threshold) {
        const DoubleArray l = AsPoints(left, "left_points", 2), r = AsPoints(right, "right_points", 2);
        Require(l.shape(0) == r.shape(0), "right_points", "as many points as left_points");
        const cv::Size s = AsSize(image_size, "image_size");
        const Eigen::Matrix3d Fm = AsMatrix3(F, "F");  // Python objects are read before the GIL is released
        UncalibratedRectification u;
        {
          py::gil_scoped_release release;
          u = StereoRectifyUncalibrated(l.data(), r.data(), static_cast<std::size_t>(l.shape(0)), Fm, s.width, s.height,
                                        threshold);
        }
        py::array_t<bool> inliers(static_cast<py::ssize_t>(u.inliers.size()));
        for (std::size_t i = 0; i < u.inliers.size(); ++i) inliers.mutable_data()[i] = u.inliers[i] != 0;
        return std::make_tuple(ToNumpy(u.H1), ToNumpy(u.H2), inliers);
      },
      py::arg("left_points"), py::arg("right_points"), py::arg("F"), py::arg("image_size"), py::arg("threshold") = 5.0);

  m.def("ros_rectified_cameras", &RosRectifiedCameras, py::arg("left"), py::arg("right"), py::arg("rectification"),
        "Left and right cameras carrying ROS camera_info's R and P (the right P with Tx = -fx' B).");

  py::class_<StereoRectifier>(m, "StereoRectifier", "Rectification maps of both cameras, built once; call it on pairs.")
      .def(py::init<const CameraModel&, const CameraModel&, const StereoRectifyResult&>(), py::arg("left"),
           py::arg("right"), py::arg("rectification"))
      .def(
          "__call__",
          [](const StereoRectifier& s, py::handle left, py::handle right) {
            py::object kl, kr;
            const cv::Mat l = AsImage(left, "left", &kl), r = AsImage(right, "right", &kr);
            std::pair<cv::Mat, cv::Mat> out;
            {
              py::gil_scoped_release release;
              out = s(l, r);
            }
            return std::make_tuple(ToArray(out.first), ToArray(out.second));
          },
          py::arg("left"), py::arg("right"))
      .def_property_readonly("rectification", &StereoRectifier::rectification);
}

}  // namespace stereorig::py_bindings
