// Python bindings of the depth-camera calibration (cpp/include/stereorig/depth/depth_calibration.h); the facade is
// python/stereorig/depth_calibration.py.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "arrays.h"
#include "modules.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/depth_calibration.h"

namespace stereorig::py_bindings {
namespace {

Eigen::Vector2d AsOffset(py::handle obj, const char* name) {
  const std::vector<double> v = AsVector(obj, name);
  Require(v.size() == 2, name, "(dx, dy) pixels, got " + std::to_string(v.size()) + " values");
  Require(std::isfinite(v[0]) && std::isfinite(v[1]), name, "finite (dx, dy) pixels");
  return {v[0], v[1]};
}

std::vector<double> AsDepths(py::handle obj, const char* name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a || obj.is_none()) throw py::type_error(std::string(name) + ": expected an array of depths in metres");
  return std::vector<double>(a.data(), a.data() + a.size());
}

template <typename T>
std::vector<T> Sequence(py::handle obj, const char* name) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    throw py::type_error(std::string(name) + ": expected a list");
  std::vector<T> out;
  for (py::handle item : obj) out.push_back(item.cast<T>());
  return out;
}

DepthCorrectionOptions Options(int degree, double reject_sigma) {
  DepthCorrectionOptions o;
  o.degree = degree;
  o.reject_sigma = reject_sigma;
  return o;
}

}  // namespace

void init_depth_calibration(py::module_& m) {
  m.def(
      "ir_to_8bit",
      [](py::handle ir, double low_percent, double high_percent) {
        py::object keep;
        const cv::Mat image = AsImage(ir, "ir", &keep, {kImageU8 | kImageU16 | kImageF32, kOneChannel});
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = IrTo8Bit(image, low_percent, high_percent);
        }
        return ToArray(out);
      },
      py::arg("ir"), py::arg("low_percent") = 0.5, py::arg("high_percent") = 99.5,
      "Percentile stretch of a one-channel uint8/uint16/float32 IR image to uint8 (read in place, new output).");

  py::class_<DepthCorrection>(m, "DepthCorrection", R"doc(
z_true = a + b z + c z^2 (metres), applied to measured depth z. DepthCorrection() is the identity.
)doc")
      .def(py::init([](double a, double b, double c) { return DepthCorrection{a, b, c}; }), py::arg("a") = 0.0,
           py::arg("b") = 1.0, py::arg("c") = 0.0)
      .def_readwrite("a", &DepthCorrection::a)
      .def_readwrite("b", &DepthCorrection::b)
      .def_readwrite("c", &DepthCorrection::c)
      .def_property_readonly("is_identity", &DepthCorrection::IsIdentity)
      .def(
          "__call__", [](const DepthCorrection& f, double z) { return f(z); }, py::arg("z"))
      .def(
          "__eq__",
          [](const DepthCorrection& a, py::object other) -> py::object {
            if (!py::isinstance<DepthCorrection>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
            return py::bool_(a == other.cast<const DepthCorrection&>());
          },
          py::arg("other"))
      .def("__repr__", [](const DepthCorrection& f) {
        char s[160];
        std::snprintf(s, sizeof s, "DepthCorrection(a=%.6g, b=%.9g, c=%.6g)", f.a, f.b, f.c);
        return std::string(s);
      });

  py::class_<DepthCorrectionFit>(m, "DepthCorrectionFit", "Raw result of the depth-correction fit.")
      .def_readonly("correction", &DepthCorrectionFit::correction)
      .def_readonly("degree", &DepthCorrectionFit::degree)
      .def_readonly("samples", &DepthCorrectionFit::samples)
      .def_readonly("rejected", &DepthCorrectionFit::rejected)
      .def_readonly("rms_before", &DepthCorrectionFit::rms_before)
      .def_readonly("rms_after", &DepthCorrectionFit::rms_after)
      .def_readonly("z_min", &DepthCorrectionFit::z_min)
      .def_readonly("z_max", &DepthCorrectionFit::z_max)
      .def_property_readonly("covariance", [](const DepthCorrectionFit& f) { return ToNumpy(f.covariance); })
      .def_readonly("view_samples", &DepthCorrectionFit::view_samples)
      .def_readonly("view_distance", &DepthCorrectionFit::view_distance)
      .def_readonly("view_bias_before", &DepthCorrectionFit::view_bias_before)
      .def_readonly("view_bias_after", &DepthCorrectionFit::view_bias_after)
      .def_readonly("view_rms_after", &DepthCorrectionFit::view_rms_after);

  m.def(
      "fit_depth_correction",
      [](py::handle z_measured, py::handle z_true, int degree, double reject_sigma) {
        const std::vector<double> zm = AsDepths(z_measured, "z_measured");
        const std::vector<double> zt = AsDepths(z_true, "z_true");
        Require(zm.size() == zt.size(), "z_true",
                "as many values as z_measured (" + std::to_string(zm.size()) + "), got " + std::to_string(zt.size()));
        py::gil_scoped_release release;
        return FitDepthCorrection(zm.data(), zt.data(), zm.size(), Options(degree, reject_sigma));
      },
      py::arg("z_measured"), py::arg("z_true"), py::arg("degree") = 2, py::arg("reject_sigma") = 3.0);

  m.def(
      "fit_depth_correction_from_planes",
      [](py::handle depth_images, py::handle ir_from_board, py::handle regions, const CameraModel& ir,
         py::handle depth_offset, int degree, double reject_sigma) {
        if (!py::isinstance<py::sequence>(depth_images) || py::isinstance<py::str>(depth_images))
          throw py::type_error("depth_images: expected a list of depth images");
        const auto poses = Sequence<Rigid3d>(ir_from_board, "ir_from_board");
        const py::sequence images = py::reinterpret_borrow<py::sequence>(depth_images);
        const py::sequence boxes = py::reinterpret_borrow<py::sequence>(regions);
        Require(
            poses.size() == images.size(), "ir_from_board",
            "one pose per depth image (" + std::to_string(images.size()) + "), got " + std::to_string(poses.size()));
        Require(py::isinstance<py::sequence>(regions) && boxes.size() == images.size(), "regions",
                "one (x0, y0, x1, y1) board rectangle per depth image");
        std::vector<py::object> keep(images.size());
        std::vector<PlaneView> views(images.size());
        for (std::size_t i = 0; i < images.size(); ++i) {
          const std::string name = "depth_images[" + std::to_string(i) + "]";
          views[i].depth = AsImage(images[i], name.c_str(), &keep[i]);
          views[i].ir_from_board = poses[i];
          const std::string rname = "regions[" + std::to_string(i) + "]";
          const std::vector<double> box = AsVector(boxes[i], rname.c_str());
          Require(box.size() == 4, rname.c_str(), "(x0, y0, x1, y1) in board metres");
          views[i].region_min = Eigen::Vector2d(box[0], box[1]);
          views[i].region_max = Eigen::Vector2d(box[2], box[3]);
        }
        const Eigen::Vector2d offset = AsOffset(depth_offset, "depth_offset");
        py::gil_scoped_release release;
        return FitDepthCorrectionFromPlanes(views, ir, offset, Options(degree, reject_sigma));
      },
      py::arg("depth_images"), py::arg("ir_from_board"), py::arg("regions"), py::arg("ir"),
      py::arg("depth_offset") = std::vector<double>{0.0, 0.0}, py::arg("degree") = 2, py::arg("reject_sigma") = 3.0,
      "Depth images are read in place (uint16 mm / float32 m).");

  m.def(
      "apply_depth_correction",
      [](py::handle depth, const DepthCorrection& correction) {
        py::object keep;
        const cv::Mat d = AsImage(depth, "depth", &keep);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = ApplyDepthCorrection(d, correction);
        }
        return ToArray(out);
      },
      py::arg("depth"), py::arg("correction"));

  py::class_<DepthCameraCalibration>(m, "DepthCameraCalibration", R"doc(
A depth camera's calibration: the IR camera (whose frame is the depth frame), the colour camera, color_from_depth,
depth_offset (dx, dy) px (the depth image is the IR image shifted by it; Kinect v1 about (-4.8, -3.9)), and the
depth correction. depth_model() is the IR model with the principal point moved by depth_offset.
)doc")
      .def(py::init<>())
      .def_readwrite("ir", &DepthCameraCalibration::ir)
      .def_readwrite("color", &DepthCameraCalibration::color)
      .def_readwrite("color_from_depth", &DepthCameraCalibration::color_from_depth)
      .def_property(
          "depth_offset",
          [](const DepthCameraCalibration& c) { return std::make_tuple(c.depth_offset.x(), c.depth_offset.y()); },
          [](DepthCameraCalibration& c, py::handle v) { c.depth_offset = AsOffset(v, "depth_offset"); })
      .def_readwrite("correction", &DepthCameraCalibration::correction)
      .def("depth_model", &DepthCameraCalibration::DepthModel)
      .def(
          "__eq__",
          [](const DepthCameraCalibration& a, py::object other) -> py::object {
            if (!py::isinstance<DepthCameraCalibration>(other))
              return py::reinterpret_borrow<py::object>(Py_NotImplemented);
            return py::bool_(a == other.cast<const DepthCameraCalibration&>());
          },
          py::arg("other"));

  m.def(
      "stereo_calibrate_depth_color",
      [](py::handle object_points, py::handle ir_points, py::handle color_points, const CameraModel& ir,
         const CameraModel& color, bool fix_intrinsics, double max_pair_rotation_deg) {
        auto views3 = [](py::handle obj, const char* name) {
          std::vector<std::vector<Eigen::Vector3d>> out;
          for (py::handle item : obj) {
            const DoubleArray a = AsPoints(item, name, 3);
            std::vector<Eigen::Vector3d> v(static_cast<std::size_t>(a.shape(0)));
            for (std::size_t i = 0; i < v.size(); ++i)
              v[i] = Eigen::Vector3d(a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]);
            out.push_back(std::move(v));
          }
          return out;
        };
        auto views2 = [](py::handle obj, const char* name) {
          std::vector<std::vector<Eigen::Vector2d>> out;
          for (py::handle item : obj) {
            const DoubleArray a = AsPoints(item, name, 2);
            std::vector<Eigen::Vector2d> v(static_cast<std::size_t>(a.shape(0)));
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = Eigen::Vector2d(a.data()[2 * i], a.data()[2 * i + 1]);
            out.push_back(std::move(v));
          }
          return out;
        };
        const auto X = views3(object_points, "object_points");
        const auto a = views2(ir_points, "ir_points");
        const auto b = views2(color_points, "color_points");
        Require(max_pair_rotation_deg > 0, "max_pair_rotation_deg", "a positive angle in degrees");
        StereoCalibrateOptions o;
        o.fix_intrinsics = fix_intrinsics;
        o.max_pair_rotation_deg = max_pair_rotation_deg;
        py::gil_scoped_release release;
        return StereoCalibrateDepthColor(X, a, b, ir, color, o);
      },
      py::arg("object_points"), py::arg("ir_points"), py::arg("color_points"), py::arg("ir"), py::arg("color"),
      py::arg("fix_intrinsics") = false, py::arg("max_pair_rotation_deg") = 5.0,
      "stereo_calibrate with the IR camera as left and the colour camera as right; the sizes may differ.");

  m.def(
      "save_depth_calibration",
      [](const DepthCameraCalibration& c, const std::string& dir) { SaveDepthCalibration(c, dir); },
      py::arg("calibration"), py::arg("dir"));
  m.def("load_depth_calibration", [](const std::string& path) { return LoadDepthCalibration(path); }, py::arg("path"));
}

}  // namespace stereorig::py_bindings
